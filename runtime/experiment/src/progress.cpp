// The progress line: redrawn in place with \r at most ten times a second, only on a terminal.
#include "tess/experiment/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace tess::experiment {

namespace {

constexpr auto kRedraw = std::chrono::milliseconds(100);

bool terminal_wanted() { return isatty(STDERR_FILENO) && !std::getenv("TESS_NO_PROGRESS"); }

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

Progress::Progress(std::string label, long total, std::string unit)
    : Progress(std::move(label), total, std::move(unit), terminal_wanted()) {}

Progress::Progress(std::string label, long total, std::string unit, bool enabled)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(long done, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  // The final count is always drawn, so the line ends showing done == total.
  if (drawn_ && now - last_ < kRedraw && done < total_) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done - first_) / elapsed : 0;
  std::string line =
      "\r" + label_ + " " + std::to_string(done) + "/" + std::to_string(total_) + " " + unit_;
  char buf[64];
  std::snprintf(buf, sizeof buf, ", %.3g %s/s", rate, unit_.c_str());
  line += buf;
  if (rate > 0 && done < total_)
    line += ", " + clock_text(static_cast<double>(total_ - done) / rate) + " left";
  if (!extra.empty()) line += ", " + extra;
  line += "\033[K";  // clears what a longer previous line left behind
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::resume_at(long done) {
  first_ = done;
  start_ = std::chrono::steady_clock::now();
}

void Progress::finish() {
  if (!drawn_) return;
  std::fputs("\n", stderr);
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace tess::experiment
