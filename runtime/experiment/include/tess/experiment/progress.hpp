// A one-line progress display for long work (demos, training, evaluation): done / total, rate
// and time left, redrawn on stderr only when stderr is a terminal (quiet in golden tests).
// CONTRACT (see dataset.hpp's note).
#pragma once
#include <chrono>
#include <string>

namespace tess::experiment {

class Progress {
 public:
  // enabled defaults to isatty(stderr) and no TESS_NO_PROGRESS in the environment.
  Progress(std::string label, long total, std::string unit);
  Progress(std::string label, long total, std::string unit, bool enabled);
  ~Progress();                                            // finishes the line if update() drew one
  void update(long done, const std::string& extra = "");  // extra: e.g. "loss 0.031"
  void finish();
  // `done` were done before this run (it resumed): the rate and time left count only this run's.
  void resume_at(long done);

 private:
  std::string label_, unit_;
  long total_ = 0, first_ = 0;
  bool enabled_ = false, drawn_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace tess::experiment
