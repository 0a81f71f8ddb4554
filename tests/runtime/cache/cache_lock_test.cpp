// The cache-entry lock against other processes (forked children): a free lock is taken, a live
// owner is waited for, a dead or stopped owner is taken over, of concurrent takers exactly one
// holds it at a time, Ctrl-C ends a wait, and a holder removes a killed owner's temporaries.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "tess/experiment/cache_lock.hpp"

namespace tess::experiment {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class CacheLockTest : public ::testing::Test {
 public:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("tess_lock_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    entry_ = dir_ / "policy-0123.tpol";
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Fast settings, so that the stale limit is reached in a test's time.
  static CacheLockOptions fast() {
    CacheLockOptions o;
    o.heartbeat = 50ms;
    o.stale = 400ms;
    o.poll = 20ms;
    return o;
  }
  // Exit status of a child, or -signal.
  static int reap(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }
  // A child that takes the lock, says so on a pipe, then runs `then` (its exit code). It ends
  // with _exit, so the lock stays unless `then` releases it.
  template <class F>
  pid_t owner(F then) {
    int p[2];
    EXPECT_EQ(::pipe(p), 0);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(p[0]);
      auto lock = std::make_unique<CacheLock>(entry_, fast());
      char c = 1;
      if (::write(p[1], &c, 1) != 1) _exit(9);
      _exit(then(lock));
    }
    ::close(p[1]);
    char c;
    EXPECT_EQ(::read(p[0], &c, 1), 1) << "the owner did not take the lock";
    ::close(p[0]);
    return pid;
  }
  // An owner that stops itself: alive, but refreshing nothing, like an owner on a lost host.
  pid_t stopped_owner() {
    return owner([](auto&) {
      ::raise(SIGSTOP);
      return 0;
    });
  }
  static void kill_stopped(pid_t pid) {
    ::kill(pid, SIGKILL);
    reap(pid);
  }
  // fast(), and why a takeover happened into `why`.
  static CacheLockOptions noting_take_over(std::string& why) {
    CacheLockOptions o = fast();
    o.on_take_over = [&why](const std::string&, const std::string& w) { why = w; };
    return o;
  }
  static std::string text(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  fs::path dir_, entry_;
};

TEST_F(CacheLockTest, TakesAFreeLockAndReleasesIt) {
  auto lock = CacheLock::try_take(entry_, fast());
  ASSERT_TRUE(lock);
  EXPECT_EQ(lock->path(), fs::path(entry_.string() + ".lock"));
  EXPECT_NE(text(lock->path()).find("pid=" + std::to_string(::getpid()) + " "), std::string::npos);
  EXPECT_FALSE(CacheLock::try_take(entry_, fast())) << "a held lock was taken again";
  lock.reset();
  EXPECT_FALSE(fs::exists(entry_.string() + ".lock"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 0)
      << "a file was left behind";
  EXPECT_TRUE(CacheLock::try_take(entry_, fast()));
}

TEST_F(CacheLockTest, WaitsForALiveOwnerWhoseHeartbeatOutlastsTheStaleLimit) {
  // The owner holds it for 1.2 s, three times the stale limit: only its heartbeat keeps it.
  const pid_t pid = owner([](auto& lock) {
    std::this_thread::sleep_for(1200ms);
    const bool lost = lock->lost();
    lock.reset();
    return lost ? 2 : 0;
  });
  CacheLockOptions o = fast();
  bool waited = false, took_over = false;
  o.on_wait = [&](const std::string& who) {
    waited = true;
    EXPECT_NE(who.find("pid " + std::to_string(pid)), std::string::npos) << who;
  };
  o.on_take_over = [&](const std::string&, const std::string&) { took_over = true; };
  const auto start = Clock::now();
  CacheLock lock(entry_, o);
  EXPECT_GE(Clock::now() - start, 900ms);
  EXPECT_TRUE(waited);
  EXPECT_FALSE(took_over);
  EXPECT_EQ(reap(pid), 0) << "the owner lost its lock";
}

// An owner that ended without releasing, as after kill -9: reaped, or a zombie not yet reaped.
void take_over_from_ended_owner(CacheLockTest& t, const fs::path& entry, pid_t pid, bool reaped) {
  if (reaped) {
    ASSERT_EQ(t.reap(pid), 0);
  } else {
    siginfo_t info{};
    ASSERT_EQ(::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT), 0);
  }
  ASSERT_TRUE(fs::exists(entry.string() + ".lock"));
  std::string why;
  CacheLockOptions o = CacheLockTest::noting_take_over(why);
  o.stale = 60s;  // so only the ended process can explain a quick takeover
  const auto start = Clock::now();
  {
    CacheLock lock(entry, o);
    EXPECT_LT(Clock::now() - start, 5s);
    EXPECT_EQ(why, "its process has ended");
    EXPECT_NE(CacheLockTest::text(lock.path()).find("pid=" + std::to_string(::getpid()) + " "),
              std::string::npos);
  }
  if (!reaped) t.reap(pid);
}

TEST_F(CacheLockTest, TakesOverAtOnceFromAnOwnerWhoseProcessEnded) {
  take_over_from_ended_owner(*this, entry_, owner([](auto&) { return 0; }), true);
}

TEST_F(CacheLockTest, TakesOverAtOnceFromAnOwnerThatIsAZombie) {
  take_over_from_ended_owner(*this, entry_, owner([](auto&) { return 0; }), false);
}

TEST_F(CacheLockTest, TakesOverFromAStoppedOwnerOnceItsHeartbeatIsStale) {
  const pid_t pid = stopped_owner();
  std::string why;
  const auto start = Clock::now();
  {
    CacheLock lock(entry_, noting_take_over(why));
    EXPECT_GE(Clock::now() - start, 350ms);
    EXPECT_EQ(why, "its lock has not been refreshed for 0.4 s");
  }
  kill_stopped(pid);
}

TEST_F(CacheLockTest, OfTwoConcurrentTakersExactlyOneWins) {
  for (int round = 0; round < 20; ++round) {
    int go[2];
    ASSERT_EQ(::pipe(go), 0);
    pid_t takers[2];
    for (pid_t& t : takers) {
      t = ::fork();
      if (t == 0) {
        ::close(go[1]);
        char c;
        if (::read(go[0], &c, 1) != 0) _exit(9);  // both start when the pipe closes
        auto lock = CacheLock::try_take(entry_, fast());
        std::this_thread::sleep_for(200ms);  // the other tries while this one holds it
        const int code = lock ? 0 : 3;
        lock.reset();
        _exit(code);
      }
    }
    ::close(go[0]);
    ::close(go[1]);
    const int a = reap(takers[0]), b = reap(takers[1]);
    ASSERT_TRUE((a == 0 && b == 3) || (a == 3 && b == 0))
        << "round " << round << ": exits " << a << ", " << b;
    ASSERT_FALSE(fs::exists(entry_.string() + ".lock"));
  }
}

TEST_F(CacheLockTest, TwoWaitersOnAStaleLockHoldItOneAtATimeAndOneTakesItOver) {
  const pid_t stopped = stopped_owner();
  const fs::path inside = dir_ / "inside", takeovers = dir_ / "takeovers";
  pid_t waiters[2];
  for (pid_t& w : waiters) {
    w = ::fork();
    if (w == 0) {
      CacheLockOptions o = fast();
      o.on_take_over = [&](const std::string&, const std::string&) {
        std::ofstream(takeovers, std::ios::app) << "x";
      };
      auto lock = std::make_unique<CacheLock>(entry_, o);
      // Only one process at a time may be here: the marker must not exist yet.
      const int fd = ::open(inside.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
      if (fd < 0) _exit(4);
      ::close(fd);
      std::this_thread::sleep_for(300ms);
      fs::remove(inside);
      const int code = lock->lost() ? 5 : 0;
      lock.reset();
      _exit(code);
    }
  }
  for (pid_t w : waiters)
    EXPECT_EQ(reap(w), 0) << "4: two holders at once, 5: a holder lost the lock";
  EXPECT_EQ(text(takeovers), "x") << "the stale lock was taken over other than once";
  kill_stopped(stopped);
}

TEST_F(CacheLockTest, InterruptEndsAWait) {
  auto held = CacheLock::try_take(entry_, fast());
  ASSERT_TRUE(held);
  std::atomic<bool> interrupt{false};
  CacheLockOptions o = fast();
  o.stale = 60s;
  o.interrupt = &interrupt;
  std::thread ctrl_c([&] {
    std::this_thread::sleep_for(200ms);
    interrupt = true;
  });
  std::string error;
  try {
    CacheLock lock(entry_, o);
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  ctrl_c.join();
  EXPECT_EQ(
      error.rfind("interrupted while waiting for '" + held->path().string() + "' (held by ", 0), 0)
      << error;
}

TEST_F(CacheLockTest, AHolderRemovesTheTemporariesOfAKilledOwner) {
  const std::string e = entry_.string();
  for (const std::string& name :
       {e + ".tmp123", e + ".json.tmp.77", e + ".partial.tmp4242", e, e + ".json", e + ".partial",
        (dir_ / "policy-0123.tpolx.tmp5").string()})
    std::ofstream(name) << "x";
  fs::create_directories(dir_ / "parts");
  for (const char* name : {"shard-1.hdf5", "shard-1.hdf5.tmp-999", "shard-12.hdf5.tmp-1"})
    std::ofstream(dir_ / "parts" / name) << "x";
  auto lock = CacheLock::try_take(entry_, fast());
  ASSERT_TRUE(lock);
  for (const std::string& file : {e, e + ".json", e + ".partial"}) lock->remove_temporaries(file);
  lock->remove_temporaries_in(dir_ / "parts");
  for (const std::string& gone : {e + ".tmp123", e + ".json.tmp.77", e + ".partial.tmp4242"})
    EXPECT_FALSE(fs::exists(gone)) << gone;
  for (const std::string& kept :
       {e, e + ".json", e + ".partial", (dir_ / "policy-0123.tpolx.tmp5").string(),
        lock->path().string(), (dir_ / "parts" / "shard-1.hdf5").string()})
    EXPECT_TRUE(fs::exists(kept)) << kept;
  EXPECT_FALSE(fs::exists(dir_ / "parts" / "shard-1.hdf5.tmp-999"));
  EXPECT_FALSE(fs::exists(dir_ / "parts" / "shard-12.hdf5.tmp-1"));
}

TEST_F(CacheLockTest, AWaiterFindsTheEntryMadeAndDoesNotMakeItAgain) {
  const pid_t pid = owner([this](auto& lock) {
    std::this_thread::sleep_for(300ms);
    std::ofstream(entry_) << "made";
    lock.reset();
    return 0;
  });
  auto lock = lock_unless_made(entry_, "train", [&] { return fs::exists(entry_); });
  EXPECT_FALSE(lock) << "the entry another run made was locked to be made again";
  EXPECT_EQ(reap(pid), 0);
  EXPECT_TRUE(lock_unless_made(dir_ / "other.tpol", "train", [] { return false; }));
}

}  // namespace
}  // namespace tess::experiment
