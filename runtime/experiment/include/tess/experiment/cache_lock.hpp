// A lock on one cache entry that concurrent runs share, on a local disk or over NFS, so that an
// entry is made once: the first run makes it while the others wait, then find it made.
//
// The lock is the file "<entry>.lock". It is taken by writing a uniquely named file holding the
// owner (host, boot id, pid, process start time) and hard-linking it to "<entry>.lock"; the taker
// owns the lock when its file's link count is 2, which is correct over NFS even when the reply
// to link() is lost (flock and fcntl locks are not dependable there). While held, a background
// thread refreshes the lock file's mtime every heartbeat. A waiter takes the lock over when the
// owner is on this host and its process is gone, or when the lock file has not changed for the
// stale limit, measured on the waiter's own clock (clocks of different hosts need not agree).
// Taking over renames the stale file to a unique name first, so of two waiters only one wins.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace tess::experiment {

struct CacheLockOptions {
  std::chrono::milliseconds heartbeat{3000};
  std::chrono::milliseconds stale{20000};  // a lock file unchanged this long has a dead owner
  std::chrono::milliseconds poll{200};     // how often a waiter looks at the lock
  // Set by Ctrl-C: a waiter stops waiting and throws std::runtime_error.
  const std::atomic<bool>* interrupt = nullptr;
  // Told once when a taker starts waiting, with the owner as "host pid N since TIME".
  std::function<void(const std::string& owner)> on_wait;
  // Told when a taker takes the lock over from a dead owner, with the owner and why.
  std::function<void(const std::string& owner, const std::string& why)> on_take_over;
};

class CacheLock {
 public:
  // Waits until this process owns "<entry>.lock" (taking it over from a dead owner).
  CacheLock(std::filesystem::path entry, CacheLockOptions options = {});
  // Owns the lock if it is free now, else returns null without waiting.
  static std::unique_ptr<CacheLock> try_take(std::filesystem::path entry,
                                             CacheLockOptions options = {});
  ~CacheLock();  // releases it
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;

  const std::filesystem::path& path() const { return lock_; }
  // Removes the temporaries "<file>.tmp*" beside `file` that a killed owner left: while the
  // lock is held, no other process writes them.
  void remove_temporaries(const std::filesystem::path& file) const;
  // As remove_temporaries, for every file "*.tmp*" in the folder `dir` of the entry's parts.
  void remove_temporaries_in(const std::filesystem::path& dir) const;
  // True when another process took the lock from this one (its heartbeat stopped for too long).
  // Both may then be making the entry, as without a lock; the heartbeat warns on stderr.
  bool lost() const { return lost_; }

 private:
  struct Deferred {};
  CacheLock(std::filesystem::path entry, CacheLockOptions options, Deferred);
  bool take();  // one attempt to create the lock file
  void heartbeat();

  std::filesystem::path lock_;
  CacheLockOptions options_;
  std::string token_, content_;
  std::thread beat_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::atomic<bool> lost_{false};
};

// Locks the cache entry `file` unless `made()`, before or after waiting for another run that
// makes it: null means it is made. Waiting is reported on stderr as stage `stage`, and
// `interrupt` (set by Ctrl-C) ends it.
std::unique_ptr<CacheLock> lock_unless_made(const std::filesystem::path& file,
                                            const std::string& stage,
                                            const std::function<bool()>& made,
                                            const std::atomic<bool>* interrupt = nullptr);

}  // namespace tess::experiment
