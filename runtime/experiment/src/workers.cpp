// parallel_map: forked workers fed item numbers over a socket each, one at a time, so that fast
// workers take more; results come back length-prefixed. A worker that dies is replaced and its
// item run again, once. Every child is reaped before returning or throwing, and a SIGINT in the
// parent stops the workers before it takes effect.
#include "tess/experiment/workers.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include "tess/base/eigen.hpp"
#ifdef _OPENMP
#include <omp.h>
#endif

namespace tess::experiment {

namespace {

// The reply header: status 0 = result, 1 = error message; then the item and the payload size.
struct Header {
  std::uint32_t status = 0;
  std::int32_t item = 0;
  std::uint64_t size = 0;
};

bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = send(fd, p, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// False on end of file or an error before n bytes arrived.
bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = read(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

std::string item_error(int item, const std::string& message) {
  return "item " + std::to_string(item) + ": " + message;
}

std::string wait_status_text(int status) {
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "stopped (wait status " + std::to_string(status) + ")";
}

// The child: one thread of its own (OpenMP's pool and Eigen's threads do not survive a fork),
// items read until the parent closes the socket, then _exit so no parent state is unwound.
[[noreturn]] void worker_main(int fd, pid_t parent, const std::function<std::string(int)>& work) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // a parent killed without a chance to clean up
  if (getppid() != parent) _exit(1);
  signal(SIGINT, SIG_DFL);
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  Eigen::setNbThreads(1);
  for (;;) {
    std::int32_t item = 0;
    if (!read_all(fd, &item, sizeof item)) _exit(0);
    Header h;
    h.item = item;
    std::string body;
    try {
      body = work(item);
    } catch (const std::exception& e) {
      h.status = 1;
      body = e.what();
    } catch (...) {
      h.status = 1;
      body = "unknown exception";
    }
    std::fflush(nullptr);
    std::cout.flush();
    h.size = body.size();
    if (!write_all(fd, &h, sizeof h) || !write_all(fd, body.data(), body.size())) _exit(1);
  }
}

volatile sig_atomic_t g_interrupted = 0;
// The write end of the guard's self-pipe: the handler also wakes a poll() that started just after
// the flag was checked, whichever thread of the process the signal was delivered to.
volatile sig_atomic_t g_wake_fd = -1;
void on_sigint(int) {
  const int saved = errno;
  g_interrupted = 1;
  if (g_wake_fd >= 0 && write(g_wake_fd, "!", 1) < 0) {
  }
  errno = saved;
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  int item = -1;  // the item it is working on, -1 when idle
};

// Owns the workers: its destructor kills and reaps whatever is still running, so no child
// outlives parallel_map, whether it returns or throws.
class Pool {
 public:
  explicit Pool(int n) : workers_(static_cast<std::size_t>(n)) {}
  ~Pool() {
    for (Worker& w : workers_) {
      if (w.fd >= 0) close(w.fd);
      if (w.pid > 0) {
        kill(w.pid, SIGKILL);
        reap(w);
      }
    }
  }
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  std::vector<Worker>& workers() { return workers_; }

  void start(Worker& w, const std::function<std::string(int)>& work) {
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
      throw std::runtime_error(std::string("parallel_map: socketpair: ") + std::strerror(errno));
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
      close(sv[0]);
      close(sv[1]);
      throw std::runtime_error(std::string("parallel_map: fork: ") + std::strerror(errno));
    }
    if (pid == 0) {
      // The sockets of earlier workers would hide their end of file from them.
      for (const Worker& other : workers_)
        if (other.fd >= 0) close(other.fd);
      close(sv[0]);
      worker_main(sv[1], parent, work);
    }
    close(sv[1]);
    w.pid = pid;
    w.fd = sv[0];
  }

  // Waits for w and returns its wait status.
  static int reap(Worker& w) {
    int status = 0;
    while (waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
    w.pid = -1;
    return status;
  }

 private:
  std::vector<Worker> workers_;
};

// Installs the SIGINT flag and its self-pipe for the duration of parallel_map, and restores the
// caller's handler.
class SigintGuard {
 public:
  SigintGuard() {
    g_interrupted = 0;
    if (pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0)
      throw std::runtime_error(std::string("parallel_map: pipe: ") + std::strerror(errno));
    sigaction(SIGINT, nullptr, &old_);
    if (old_.sa_handler == SIG_IGN) return;  // the caller ignores interrupts: so do we
    g_wake_fd = wake_[1];
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
  }
  ~SigintGuard() {
    sigaction(SIGINT, &old_, nullptr);
    g_wake_fd = -1;
    close(wake_[0]);
    close(wake_[1]);
  }
  SigintGuard(const SigintGuard&) = delete;
  SigintGuard& operator=(const SigintGuard&) = delete;

  // Readable once a SIGINT arrived.
  int wake_fd() const { return wake_[0]; }

 private:
  struct sigaction old_ {};
  int wake_[2] = {-1, -1};
};

struct Interrupted {};

bool send_item(Worker& w, int item) {
  const std::int32_t i = item;
  w.item = item;
  return write_all(w.fd, &i, sizeof i);
}

std::vector<std::string> run_forked(int jobs, int items,
                                    const std::function<std::string(int)>& work,
                                    const OnResult& on_result) {
  std::vector<std::string> out(static_cast<std::size_t>(items));
  // Buffered output would otherwise be written again by every child that flushes.
  std::fflush(nullptr);
  std::cout.flush();
  std::cerr.flush();
  bool interrupted = false;
  try {
    SigintGuard sigint;
    Pool pool(jobs);
    int next = 0, done = 0;
    std::vector<int> deaths(static_cast<std::size_t>(items), 0);  // workers each item has seen die
    // A worker whose socket closed died (unless a Ctrl-C that reached the whole process group
    // killed it): a new worker takes its place and runs its item again, since an item's result
    // does not depend on the process that computes it. A second death on one item is an error
    // naming the item, the worker and how it died.
    auto replace = [&](Worker& w) {
      for (;;) {
        const int item = w.item;
        const pid_t pid = w.pid;
        close(w.fd);
        w.fd = -1;
        const int status = Pool::reap(w);
        if (g_interrupted) throw Interrupted{};
        const std::string how = "worker " + std::to_string(pid) + " " + wait_status_text(status);
        if (++deaths[static_cast<std::size_t>(item)] > 1)
          throw std::runtime_error(
              item_error(item, how + ", the second worker to die on this item"));
        std::fprintf(stderr, "warning: parallel_map: item %d: %s; it runs again in a new worker\n",
                     item, how.c_str());
        pool.start(w, work);
        if (send_item(w, item)) return;
      }
    };
    for (Worker& w : pool.workers()) {
      pool.start(w, work);
      if (!send_item(w, next++)) replace(w);
    }
    std::vector<pollfd> fds;
    while (done < items) {
      if (g_interrupted) throw Interrupted{};
      fds.clear();
      fds.push_back({sigint.wake_fd(), POLLIN, 0});
      for (const Worker& w : pool.workers())
        if (w.item >= 0) fds.push_back({w.fd, POLLIN, 0});
      if (poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("parallel_map: poll: ") + std::strerror(errno));
      }
      for (Worker& w : pool.workers()) {
        if (w.item < 0) continue;
        const auto it =
            std::find_if(fds.begin(), fds.end(), [&](const pollfd& p) { return p.fd == w.fd; });
        if (it == fds.end() || it->revents == 0) continue;
        Header h;
        if (!read_all(w.fd, &h, sizeof h) || h.item != w.item) {
          replace(w);
          continue;
        }
        std::string body(h.size, '\0');
        if (!read_all(w.fd, body.data(), body.size())) {
          replace(w);
          continue;
        }
        if (h.status != 0) throw std::runtime_error(item_error(w.item, body));
        out[static_cast<std::size_t>(w.item)] = std::move(body);
        const int item = w.item;
        w.item = -1;
        ++done;
        if (on_result) on_result(item, out[static_cast<std::size_t>(item)], done);
        if (next < items) {
          if (!send_item(w, next++)) replace(w);
        } else {
          close(w.fd);  // end of file: the worker exits
          w.fd = -1;
          const pid_t pid = w.pid;
          const int status = Pool::reap(w);
          if (g_interrupted) throw Interrupted{};
          // Its results had all arrived, so nothing is lost; say so, since it should not happen.
          if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
            std::fprintf(stderr, "warning: parallel_map: worker %d %s after its last item\n",
                         static_cast<int>(pid), wait_status_text(status).c_str());
        }
      }
    }
  } catch (const Interrupted&) {
    interrupted = true;
  }
  if (interrupted) {
    // The workers are gone; now the interrupt does what the caller's handler says.
    raise(SIGINT);
    throw std::runtime_error("parallel_map: interrupted");
  }
  return out;
}

}  // namespace

std::vector<std::string> parallel_map(int jobs, int items,
                                      const std::function<std::string(int item)>& work,
                                      const std::function<void(int done)>& on_done) {
  OnResult on_result;
  if (on_done) on_result = [&](int, const std::string&, int done) { on_done(done); };
  return parallel_map_items(jobs, items, work, on_result);
}

std::vector<std::string> parallel_map_items(int jobs, int items,
                                            const std::function<std::string(int item)>& work,
                                            const OnResult& on_result) {
  if (items < 0)
    throw std::invalid_argument("parallel_map: items must be >= 0, got " + std::to_string(items));
  const int workers = std::min(jobs, items);
  if (workers > 1) return run_forked(workers, items, work, on_result);
  std::vector<std::string> out(static_cast<std::size_t>(items));
  for (int i = 0; i < items; ++i) {
    try {
      out[static_cast<std::size_t>(i)] = work(i);
    } catch (const std::exception& e) {
      throw std::runtime_error(item_error(i, e.what()));
    }
    if (on_result) on_result(i, out[static_cast<std::size_t>(i)], i + 1);
  }
  return out;
}

int default_jobs() {
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

}  // namespace tess::experiment
