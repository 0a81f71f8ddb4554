// parallel_map: results in item order whatever the worker count, errors named by item, a worker
// that dies replaced and its item run again (a second death on it named by item and worker), no
// child left behind (also when the caller throws), SIGINT stops the workers, and workers forked
// after an OpenMP parallel region still compute.
#include "tess/experiment/workers.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <regex>
#include <stdexcept>
#include <thread>
#include "tess/base/eigen.hpp"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace tess::experiment {
namespace {

// True when this process has no child left, zombie or running.
bool no_children() {
  errno = 0;
  return waitpid(-1, nullptr, WNOHANG) == -1 && errno == ECHILD;
}

// Uneven work so that the dynamic queue hands items out of order.
std::string slow_square(int i) {
  if (i % 3 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return std::to_string(i * i) + std::string(static_cast<std::size_t>(i) * 1000, 'x');
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Workers, ResultsInItemOrderForAnyJobs) {
  std::vector<std::string> expected;
  for (int i = 0; i < 25; ++i) expected.push_back(slow_square(i));
  for (int jobs : {1, 2, 3}) {
    std::vector<int> progress;
    const auto got = parallel_map(jobs, 25, slow_square, [&](int d) { progress.push_back(d); });
    EXPECT_EQ(got, expected) << "jobs " << jobs;
    ASSERT_EQ(progress.size(), 25u) << "jobs " << jobs;
    for (int k = 0; k < 25; ++k) EXPECT_EQ(progress[static_cast<std::size_t>(k)], k + 1);
    EXPECT_TRUE(no_children()) << "jobs " << jobs;
  }
  EXPECT_TRUE(parallel_map(3, 0, slow_square).empty());
  std::vector<std::string> arrived(25);
  parallel_map_items(2, 25, slow_square, [&](int item, const std::string& result, int) {
    arrived[static_cast<std::size_t>(item)] = result;
  });
  EXPECT_EQ(arrived, expected);
}

TEST(Workers, LargeResultsCrossThePipe) {
  const auto big = [](int i) {
    return std::string(300000 + static_cast<std::size_t>(i), static_cast<char>('a' + i));
  };
  const auto got = parallel_map(2, 4, big);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], big(i));
  EXPECT_TRUE(no_children());
}

TEST(Workers, AnExceptionIsReportedWithItsItem) {
  const auto work = [](int i) -> std::string {
    if (i == 7) throw std::invalid_argument("bad layout for tuple 7");
    return std::to_string(i);
  };
  for (int jobs : {1, 2, 3}) {
    EXPECT_EQ(message_of([&] { parallel_map(jobs, 12, work); }), "item 7: bad layout for tuple 7")
        << "jobs " << jobs;
    EXPECT_TRUE(no_children()) << "jobs " << jobs;
  }
}

// Once per call, the worker that takes item 4 kills itself (a marker file remembers it): a new
// worker runs item 4 again and every result arrives.
TEST(Workers, AKilledWorkerIsReplacedAndItsItemRunsAgain) {
  const pid_t parent = getpid();
  const std::string marker = "/tmp/tess_workers_killed_" + std::to_string(parent);
  for (int jobs : {2, 3}) {
    unlink(marker.c_str());
    const auto work = [&](int i) -> std::string {
      if (i == 4 && getpid() != parent && access(marker.c_str(), F_OK) != 0) {
        close(open(marker.c_str(), O_CREAT | O_WRONLY, 0644));
        raise(SIGKILL);
      }
      return slow_square(i);
    };
    std::vector<std::string> expected;
    for (int i = 0; i < 9; ++i) expected.push_back(slow_square(i));
    EXPECT_EQ(parallel_map(jobs, 9, work), expected) << "jobs " << jobs;
    EXPECT_EQ(access(marker.c_str(), F_OK), 0) << "no worker was killed, jobs " << jobs;
    EXPECT_TRUE(no_children()) << "jobs " << jobs;
  }
  unlink(marker.c_str());
}

// An item that kills every worker it is given is reported after the second.
TEST(Workers, AnItemThatKillsTwoWorkersIsReportedWithItsItemAndWorker) {
  const pid_t parent = getpid();
  const auto work = [parent](int i) -> std::string {
    if (i == 4 && getpid() != parent) raise(SIGKILL);
    return std::to_string(i);
  };
  const std::string m = message_of([&] { parallel_map(2, 9, work); });
  EXPECT_TRUE(std::regex_search(
      m, std::regex("^item 4: worker [0-9]+ killed by signal 9 \\(Killed\\), the second worker "
                    "to die on this item$")))
      << m;
  EXPECT_TRUE(no_children());
}

TEST(Workers, AWorkerThatExitsIsReportedWithItsItem) {
  const pid_t parent = getpid();
  const auto work = [parent](int i) -> std::string {
    if (i == 2 && getpid() != parent) _exit(3);
    return std::to_string(i);
  };
  const std::string m = message_of([&] { parallel_map(3, 6, work); });
  EXPECT_TRUE(
      std::regex_search(m, std::regex("^item 2: worker [0-9]+ exited with status 3, the second")))
      << m;
  EXPECT_TRUE(no_children());
}

TEST(Workers, NoChildOutlivesACallerThatThrows) {
  const auto slow = [](int i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return std::to_string(i);
  };
  EXPECT_THROW(parallel_map(2, 10, slow,
                            [](int done) {
                              if (done == 2) throw std::logic_error("caller gave up");
                            }),
               std::logic_error);
  EXPECT_TRUE(no_children());
}

// In a child process (SIGINT's default action would end the test runner): the interrupted map
// reaps its workers, then dies of SIGINT itself; the workers' pids it reported are gone.
TEST(Workers, SigintStopsTheWorkers) {
  int pids[2];
  ASSERT_EQ(pipe(pids), 0);
  const pid_t runner = fork();
  ASSERT_GE(runner, 0);
  if (runner == 0) {
    close(pids[0]);
    parallel_map(2, 4, [&](int) -> std::string {
      const pid_t me = getpid();
      if (write(pids[1], &me, sizeof me) != sizeof me) _exit(5);
      std::this_thread::sleep_for(std::chrono::seconds(30));
      return "";
    });
    _exit(0);
  }
  close(pids[1]);
  pid_t workers[2];
  for (pid_t& w : workers) ASSERT_EQ(read(pids[0], &w, sizeof w), static_cast<ssize_t>(sizeof w));
  close(pids[0]);
  const auto start = std::chrono::steady_clock::now();
  kill(runner, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(runner, &status, 0), runner);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  ASSERT_TRUE(WIFSIGNALED(status)) << status;
  EXPECT_EQ(WTERMSIG(status), SIGINT);
  for (pid_t w : workers) {
    errno = 0;
    EXPECT_EQ(kill(w, 0), -1) << "worker " << w << " is still there";
    EXPECT_EQ(errno, ESRCH);
  }
  EXPECT_TRUE(no_children());
}

// libgomp's thread pool does not exist in a forked child; workers must still run Eigen and
// OpenMP code (on their one thread) after the parent ran a multi-threaded region.
TEST(Workers, ForkAfterAnOpenMPRegion) {
#ifdef _OPENMP
  omp_set_num_threads(2);  // the children inherit this setting: the workers must override it
#endif
  Eigen::setNbThreads(2);
  double parent_sum = 0;
#pragma omp parallel for reduction(+ : parent_sum)
  for (int i = 0; i < 1000; ++i) parent_sum += i;
  ASSERT_EQ(parent_sum, 499500);
  const auto work = [](int i) {
    Eigen::MatrixXf a = Eigen::MatrixXf::Constant(200, 200, 0.5f + i);
    const Eigen::MatrixXf b = a * a;
    double s = 0;
#pragma omp parallel for reduction(+ : s)
    for (int k = 0; k < 100; ++k) s += k;
    return std::to_string(b(0, 0)) + " " + std::to_string(s);
  };
  std::vector<std::string> expected;
  for (int i = 0; i < 4; ++i) expected.push_back(work(i));
  EXPECT_EQ(parallel_map(2, 4, work), expected);
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  Eigen::setNbThreads(1);
  EXPECT_TRUE(no_children());
}

}  // namespace
}  // namespace tess::experiment
