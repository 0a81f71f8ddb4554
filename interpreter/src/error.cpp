// Formatting of diagnostics and name suggestions.
#include "tess/lang/error.hpp"

#include <algorithm>

namespace tess::lang {

Source::Source(std::string n, std::string t) : name(std::move(n)), text(std::move(t)) {
  line_starts_.push_back(0);
  for (size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') line_starts_.push_back(i + 1);
}

std::string Source::line(int number) const {
  if (number < 1 || number > static_cast<int>(line_starts_.size())) return "";
  size_t begin = line_starts_[number - 1];
  size_t end = text.find('\n', begin);
  if (end == std::string::npos) end = text.size();
  std::string s = text.substr(begin, end - begin);
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

namespace {

// Lines longer than this (in bytes) show kWindow bytes either side of the column instead.
constexpr size_t kLongLine = 1000;
constexpr size_t kWindow = 80;

std::string where(const SourcePos& p) {
  if (!p.source) return "<unknown>";
  if (p.line == 0) return p.source->name;  // about a whole file, or the command line
  return p.source->name + ":" + std::to_string(p.line) + ":" + std::to_string(p.col);
}

}  // namespace

std::string format(const Diagnostic& d) {
  std::string out = where(d.pos) + ": error: " + d.message + "\n";
  if (d.pos.source && d.pos.line > 0) {
    std::string number = std::to_string(d.pos.line);
    std::string text = d.pos.source->line(d.pos.line);
    std::string gutter(number.size(), ' ');
    int col = d.pos.col;
    if (text.size() > kLongLine) {
      // A long line shows only a window around the column, marked with "..." where cut.
      auto boundary = [&](size_t i) {  // never inside a UTF-8 character
        while (i > 0 && i < text.size() && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80)
          --i;
        return i;
      };
      size_t at = std::min(static_cast<size_t>(std::max(col, 1) - 1), text.size());
      size_t begin = boundary(at > kWindow ? at - kWindow : 0);
      size_t end = boundary(std::min(text.size(), at + kWindow));
      std::string window = text.substr(begin, end - begin);
      col -= static_cast<int>(begin);
      if (begin > 0) window = "..." + window, col += 3;
      if (end < text.size()) window += "...";
      text = window;
    }
    out += " " + number + " | " + text + "\n";
    // Keep tabs in the caret line so the caret sits under the right column.
    std::string pad;
    for (int i = 0; i + 1 < col && i < static_cast<int>(text.size()); ++i)
      pad += text[i] == '\t' ? '\t' : ' ';
    out += " " + gutter + " | " + pad + "^\n";
  }
  if (!d.stack.empty()) {
    out += "stack traceback:\n";
    for (const StackEntry& e : d.stack) {
      if (e.elided) {
        out += "  ... (" + e.function + " more)\n";
        continue;
      }
      out += "  " + (e.where.source ? where(e.where) : std::string("[builtin]")) + ": in " +
             (e.function.empty() ? std::string("main chunk") : "function '" + e.function + "'") +
             "\n";
    }
  }
  return out;
}

ScriptError::ScriptError(Diagnostic d)
    : std::runtime_error(d.message), diagnostics_{std::move(d)} {}

ScriptError::ScriptError(std::vector<Diagnostic> ds)
    : std::runtime_error(ds.empty() ? "error" : ds.front().message), diagnostics_(std::move(ds)) {}

std::string ScriptError::formatted() const {
  std::string out;
  for (const Diagnostic& d : diagnostics_) out += format(d);
  return out;
}

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
// neighbouring letters ("cuont" -> "count") each cost one.
int edit_distance(const std::string& a, const std::string& b) {
  size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      d[i][j] =
          std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string suggest(const std::string& name, const std::vector<std::string>& candidates) {
  // Allow about one edit per three letters, and never a full rewrite of a short name; the
  // first of equally close candidates wins.
  std::string best;
  int size = static_cast<int>(name.size());
  int best_distance = std::max(1, size / 3) + 1;
  for (const std::string& c : candidates) {
    if (c == name || c.empty()) continue;
    int d = edit_distance(name, c);
    if (d < best_distance && d < size) {
      best = c;
      best_distance = d;
    }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

}  // namespace tess::lang
