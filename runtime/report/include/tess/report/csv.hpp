// CSV files (RFC 4180 quoting) for the tables behind the plots, written atomically, and a
// reader for them and for the paper's reference tables.
#pragma once
#include <string>
#include <vector>

namespace tess::report {

struct CsvTable {
  std::vector<std::string> header = {};
  std::vector<std::vector<std::string>> rows = {};
  // Index of a header column; throws naming the column and the file when absent.
  int column(const std::string& name) const;
  std::string source = {};  // the file it was read from
};

// Every row must have header.size() cells.
void write_csv(const std::string& path, const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows);
CsvTable read_csv(const std::string& path);

// One CSV line (no line end) of the fields, quoted where they need it.
std::string csv_line(const std::vector<std::string>& fields);

}  // namespace tess::report
