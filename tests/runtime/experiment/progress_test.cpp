// The progress line is drawn on a terminal (a pseudo-terminal here) and nowhere else: not into a
// file or a pipe, and not when TESS_NO_PROGRESS is set; a resumed run's rate counts only its work.
#include "tess/experiment/progress.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace tess::experiment {
namespace {

// Runs f with stderr pointing at fd and returns.
template <class F>
void with_stderr(int fd, F&& f) {
  std::fflush(stderr);
  const int saved = dup(STDERR_FILENO);
  dup2(fd, STDERR_FILENO);
  f();
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
}

std::string drain(int fd) {
  std::string out;
  char buf[4096];
  const int flags = fcntl(fd, F_GETFL);
  fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  for (ssize_t n; (n = read(fd, buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  return out;
}

void run_progress() {
  Progress p("evaluate", 10, "episodes");
  for (long i = 1; i <= 10; ++i) p.update(i, "tuple 3");
}

TEST(Progress, SilentWhenStderrIsAPipe) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  with_stderr(fds[1], run_progress);
  close(fds[1]);
  EXPECT_EQ(drain(fds[0]), "");
  close(fds[0]);
}

TEST(Progress, DrawnOnATerminalUnlessDisabled) {
  int master = -1, slave = -1;
  ASSERT_EQ(openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  unsetenv("TESS_NO_PROGRESS");
  with_stderr(slave, run_progress);
  const std::string shown = drain(master);
  EXPECT_NE(shown.find("\revaluate 1/10 episodes"), std::string::npos) << shown;
  EXPECT_NE(shown.find("evaluate 10/10 episodes"), std::string::npos) << shown;
  EXPECT_NE(shown.find("tuple 3"), std::string::npos) << shown;
  setenv("TESS_NO_PROGRESS", "1", 1);
  with_stderr(slave, run_progress);
  unsetenv("TESS_NO_PROGRESS");
  EXPECT_EQ(drain(master), "");
  close(slave);
  close(master);
}

TEST(Progress, ExplicitlyDisabledOrEnabled) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  with_stderr(fds[1], [] {
    Progress off("train", 5, "steps", false);
    off.update(5, "loss 0.031");
    Progress on("train", 5, "steps", true);
    on.update(5, "loss 0.031");
  });
  close(fds[1]);
  const std::string shown = drain(fds[0]);
  close(fds[0]);
  EXPECT_EQ(shown.find("train"), shown.rfind("train")) << "drawn twice: " << shown;
  EXPECT_NE(shown.find("train 5/5 steps"), std::string::npos) << shown;
  EXPECT_NE(shown.find("loss 0.031"), std::string::npos) << shown;
  EXPECT_EQ(shown.back(), '\n');
}

// Resumed at 900 of 1000 steps, 10 steps in 50 ms or more: at most 200 steps/s, where counting
// the 900 done before would claim 18000.
TEST(Progress, AResumedRunsRateCountsOnlyItsOwnWork) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  with_stderr(fds[1], [] {
    Progress p("train", 1000, "steps", true);
    p.resume_at(900);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    p.update(910);
  });
  close(fds[1]);
  const std::string shown = drain(fds[0]);
  close(fds[0]);
  const std::size_t at = shown.find("train 910/1000 steps, ");
  ASSERT_NE(at, std::string::npos) << shown;
  EXPECT_LE(std::stod(shown.substr(at + 22)), 200.0) << shown;
}

}  // namespace
}  // namespace tess::experiment
