// CSV, JSON and aligned-table renderings, and the atomic file write they share.
#include "tess/design/output.hpp"

#include <cstdio>
#include <sstream>

#include "tess/base/atomic_file.hpp"

namespace tess::design {

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

// Columns padded to their widest cell; numeric-looking columns are right-aligned.
std::string align(const std::vector<std::vector<std::string>>& cells,
                  const std::vector<bool>& right) {
  std::vector<size_t> width;
  for (const auto& row : cells)
    for (size_t c = 0; c < row.size(); ++c) {
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], row[c].size());
    }
  std::string out;
  for (size_t r = 0; r < cells.size(); ++r) {
    std::string line;
    for (size_t c = 0; c < cells[r].size(); ++c) {
      std::string pad(width[c] - cells[r][c].size(), ' ');
      line += (c ? "  " : "") + (right[c] ? pad + cells[r][c] : cells[r][c] + pad);
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
    if (r == 0) {
      size_t total = 0;
      for (size_t c = 0; c < width.size(); ++c) total += width[c] + (c ? 2 : 0);
      out += std::string(total, '-') + "\n";
    }
  }
  return out;
}

std::string fixed3(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", x);
  return buf;
}

std::string factor_list(const Space& s, const std::vector<int>& factors) {
  std::string out;
  for (size_t j = 0; j < factors.size(); ++j) out += (j ? "," : "") + s.factors[factors[j]].name;
  return out;
}

}  // namespace

std::string to_csv(const Design& d) {
  const Space& s = *d.space;
  std::string out;
  for (size_t f = 0; f < s.factors.size(); ++f)
    out.append(f ? "," : "").append(csv_field(s.factors[f].name));
  out += "\n";
  for (const Tuple& t : d.rows) {
    for (size_t f = 0; f < t.size(); ++f)
      out.append(f ? "," : "").append(csv_field(s.factors[f].levels[t[f]].name));
    out += "\n";
  }
  return out;
}

std::string to_json(const Design& d) {
  const Space& s = *d.space;
  std::string out = "{\"space\": " + json_string(s.name) + ", \"factors\": [";
  for (size_t f = 0; f < s.factors.size(); ++f)
    out += (f ? ", " : "") + json_string(s.factors[f].name);
  out += "], \"rows\": [";
  for (size_t r = 0; r < d.rows.size(); ++r) {
    out += r ? ",\n  {" : "\n  {";
    for (size_t f = 0; f < s.factors.size(); ++f)
      out += (f ? ", " : "") + json_string(s.factors[f].name) + ": " +
             json_string(s.factors[f].levels[d.rows[r][f]].name);
    out += "}";
  }
  out += d.rows.empty() ? "], \"notes\": [" : "\n], \"notes\": [";
  for (size_t n = 0; n < d.notes.size(); ++n) out += (n ? ", " : "") + json_string(d.notes[n]);
  return out + "]}\n";
}

std::string to_table(const Design& d, size_t max_rows) {
  const Space& s = *d.space;
  std::vector<std::vector<std::string>> cells(1, {"#"});
  for (const Factor& f : s.factors) cells[0].push_back(f.name);
  size_t shown = max_rows && max_rows < d.rows.size() ? max_rows : d.rows.size();
  for (size_t r = 0; r < shown; ++r) {
    std::vector<std::string> row{std::to_string(r)};
    for (size_t f = 0; f < s.factors.size(); ++f)
      row.push_back(s.factors[f].levels[d.rows[r][f]].name);
    cells.push_back(row);
  }
  std::vector<bool> right(s.factors.size() + 1, false);
  right[0] = true;
  std::string out = align(cells, right);
  if (shown < d.rows.size()) out += "... " + std::to_string(d.rows.size() - shown) + " more\n";
  out += std::to_string(d.rows.size()) + (d.rows.size() == 1 ? " tuple" : " tuples") + "\n";
  for (const std::string& note : d.notes) out += "note: " + note + "\n";
  return out;
}

std::string to_table(const CoverageReport& r) {
  const Space& s = *r.space;
  std::vector<std::vector<std::string>> cells(1);
  for (const Factor& f : s.factors) cells[0].push_back(f.name);
  cells[0].push_back("in_train");
  cells[0].push_back("seen");
  for (const auto& subset : r.subsets) cells[0].push_back(factor_list(s, subset));
  for (const TupleCoverage& row : r.rows) {
    std::vector<std::string> line;
    for (size_t f = 0; f < s.factors.size(); ++f)
      line.push_back(s.factors[f].levels[row.tuple[f]].name);
    line.push_back(row.in_train ? "yes" : "no");
    line.push_back(std::to_string(row.seen) + "/" + std::to_string(r.subsets.size()));
    for (bool seen : row.seen_each) line.push_back(seen ? "seen" : "-");
    cells.push_back(line);
  }
  std::vector<bool> right(cells[0].size(), false);
  std::string out = align(cells, right) + "\n";
  std::vector<std::vector<std::string>> totals{
      {"factors", "test combos", "seen in train", "test tuples seen"}};
  for (const SubsetTotal& t : r.totals)
    totals.push_back({factor_list(s, t.factors), std::to_string(t.test_tuples),
                      std::to_string(t.seen),
                      std::to_string(t.test_rows_seen) + "/" + std::to_string(r.rows.size())});
  out += align(totals, {false, true, true, true});
  out += "seen count histogram:";
  for (size_t c = 0; c < r.histogram.size(); ++c)
    out.append(" ").append(std::to_string(c)).append(":").append(std::to_string(r.histogram[c]));
  return out + "\n";
}

std::string to_table(const ShiftReport& r) {
  std::vector<std::vector<std::string>> cells{
      {"factor", "marginal", "compositional", "unsupported"}};
  for (const FactorShift& f : r.factors)
    cells.push_back(
        {f.name, fixed3(f.marginal), fixed3(f.compositional), std::to_string(f.unsupported)});
  return align(cells, {false, true, true, true});
}

void write_text_file(const std::string& path, const std::string& text) {
  try {
    base::write_file_atomic(path, text);
  } catch (const base::AtomicWriteError& e) {
    using Step = base::AtomicWriteError::Step;
    const std::string where = "cannot write '" + path + "': ";
    if (e.step == Step::create) throw DesignError(where + "cannot create '" + e.temp + "'");
    if (e.step == Step::write) throw DesignError(where + "writing '" + e.temp + "' failed");
    throw DesignError(where + "renaming the temporary file failed");
  }
}

}  // namespace tess::design
