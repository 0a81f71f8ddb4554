// Text forms of designs and diagnosis reports: CSV, JSON and aligned tables for people.
#pragma once

#include <string>

#include "tess/design/design.hpp"
#include "tess/design/diagnosis.hpp"

namespace tess::design {

// Header = factor names, rows = level names; fields quoted per RFC 4180 when needed.
std::string to_csv(const Design& d);
// {"space": ..., "factors": [...], "rows": [{"factor": "level", ...}, ...], "notes": [...]}
std::string to_json(const Design& d);
// An aligned table with a row-number column, then the notes; `max_rows` rows at most (0 = all).
std::string to_table(const Design& d, size_t max_rows = 0);
std::string to_table(const CoverageReport& r);
std::string to_table(const ShiftReport& r);

// Writes through a temporary file renamed into place, so readers never see half a file.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace tess::design
