// CSV writing with RFC 4180 quoting (atomic) and the matching reader.
#include "tess/report/csv.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io.hpp"

namespace tess::report {

std::string csv_line(const std::vector<std::string>& fields) {
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string& f = fields[i];
    if (i) line += ',';
    const bool quote = f.find_first_of(",\"\r\n") != std::string::npos ||
                       (!f.empty() && (f.front() == ' ' || f.back() == ' '));
    if (!quote) {
      line += f;
      continue;
    }
    line += '"';
    for (char c : f) {
      if (c == '"') line += '"';
      line += c;
    }
    line += '"';
  }
  return line;
}

void write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows) {
  if (header.empty()) throw std::invalid_argument("write_csv '" + path + "': empty header");
  std::string text = csv_line(header) + "\n";
  for (size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != header.size()) {
      throw std::invalid_argument("write_csv '" + path + "': row " + std::to_string(r) + " has " +
                                  std::to_string(rows[r].size()) + " cells, the header has " +
                                  std::to_string(header.size()));
    }
    text += csv_line(rows[r]) + "\n";
  }
  detail::write_file_atomic(path, text);
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();

  // One pass of a small state machine: fields, quoted fields (with "" for a quote), records.
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, field_started = false;
  int line = 1, quote_line = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"' && !field_started) {
      quoted = true;
      field_started = true;
      quote_line = line;
    } else if (c == ',') {
      record.push_back(field);
      field.clear();
      field_started = false;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      record.push_back(field);
      records.push_back(record);
      record.clear();
      field.clear();
      field_started = false;
      ++line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) {
    throw std::runtime_error(path + ":" + std::to_string(quote_line) + ": unterminated quote");
  }
  if (field_started || !record.empty()) {
    record.push_back(field);
    records.push_back(record);
  }
  if (records.empty()) throw std::runtime_error(path + ": empty CSV file (no header)");
  CsvTable t;
  t.source = path;
  t.header = records.front();
  for (size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != t.header.size()) {
      throw std::runtime_error(path + ": record " + std::to_string(r) + " has " +
                               std::to_string(records[r].size()) + " fields, the header has " +
                               std::to_string(t.header.size()));
    }
    t.rows.push_back(records[r]);
  }
  return t;
}

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  std::string have;
  for (const std::string& h : header) have += (have.empty() ? "" : ", ") + h;
  throw std::invalid_argument((source.empty() ? std::string("csv") : source) + ": no column '" +
                              name + "' (columns: " + have + ")");
}

}  // namespace tess::report
