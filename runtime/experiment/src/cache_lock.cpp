// The cache-entry lock: link()-created lock file, heartbeat thread, takeover of dead owners.
#include "tess/experiment/cache_lock.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tess::experiment {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "unknown";
  for (char* c = name; *c; ++c)
    if (*c == ' ' || *c == '=') *c = '_';
  return name;
}

// The boot id tells two machines (or containers) that share a host name apart.
std::string boot_id() {
  std::string id = first_line("/proc/sys/kernel/random/boot_id");
  return id.empty() ? "unknown" : id;
}

// Field n (from 1) of /proc/PID/stat, "" when the process is gone.
std::string stat_field(long pid, int n) {
  const std::string stat = first_line("/proc/" + std::to_string(pid) + "/stat");
  const auto paren = stat.rfind(')');  // the command name (field 2) may hold spaces
  if (paren == std::string::npos) return "";
  std::istringstream fields(stat.substr(paren + 1));
  std::string f;
  for (int i = 3; i <= n && fields >> f; ++i) {
  }
  return f;
}

// The process's start time in clock ticks since boot, so that a pid reused by a new process is
// not taken for the owner.
std::string start_time(long pid) { return stat_field(pid, 22); }

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char out[32];
  std::strftime(out, sizeof out, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return out;
}

// The owner a lock file names: "host=H boot=B pid=P start=S since=T token=K".
struct Owner {
  std::string host, boot, pid, start, since, token;

  static Owner parse(const std::string& content) {
    Owner o;
    std::istringstream in(content);
    std::string field;
    while (in >> field) {
      const auto eq = field.find('=');
      if (eq == std::string::npos) continue;
      const std::string k = field.substr(0, eq), v = field.substr(eq + 1);
      if (k == "host")
        o.host = v;
      else if (k == "boot")
        o.boot = v;
      else if (k == "pid")
        o.pid = v;
      else if (k == "start")
        o.start = v;
      else if (k == "since")
        o.since = v;
      else if (k == "token")
        o.token = v;
    }
    return o;
  }

  std::string describe() const {
    if (host.empty()) return "an unknown owner";
    return host + " pid " + pid + " since " + since;
  }

  // Only for an owner on this machine: whether its process has ended (or its pid was reused).
  bool gone_here() const {
    if (host != host_name() || boot != boot_id() || pid.empty() ||
        pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9)
      return false;
    const long p = std::stol(pid);
    if (::kill(static_cast<pid_t>(p), 0) != 0 && errno == ESRCH) return true;
    const std::string state = stat_field(p, 3);
    if (state == "Z" || state == "X") return true;  // ended, not yet reaped by its parent
    const std::string now = start_time(p);
    return !now.empty() && !start.empty() && now != start;
  }
};

// What a waiter sees of a lock file. It is opened each time, since over NFS open() revalidates
// the cached attributes (close-to-open consistency) where stat() may not.
struct Look {
  bool exists = false;
  std::string content;
  ino_t ino = 0;
  long mtime_s = 0, mtime_ns = 0;
  bool same(const Look& o) const {
    return exists == o.exists && content == o.content && ino == o.ino && mtime_s == o.mtime_s &&
           mtime_ns == o.mtime_ns;
  }
};

Look look(const fs::path& path, bool touch = false) {
  Look l;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return l;
  struct stat st {};
  char buf[1024];
  ssize_t n = 0;
  if (::fstat(fd, &st) == 0 && (n = ::read(fd, buf, sizeof buf)) >= 0) {
    l.exists = true;
    l.content.assign(buf, static_cast<size_t>(n));
    l.ino = st.st_ino;
    l.mtime_s = st.st_mtim.tv_sec;
    l.mtime_ns = st.st_mtim.tv_nsec;
  }
  if (touch && l.exists) ::futimens(fd, nullptr);
  ::close(fd);
  return l;
}

std::atomic<unsigned> g_counter{0};

}  // namespace

CacheLock::CacheLock(fs::path entry, CacheLockOptions options, Deferred)
    : lock_(entry.string() + ".lock"), options_(std::move(options)) {
  const std::string pid = std::to_string(::getpid());
  token_ = host_name() + "." + pid + "." + std::to_string(g_counter++);
}

CacheLock::CacheLock(fs::path entry, CacheLockOptions options)
    : CacheLock(std::move(entry), std::move(options), Deferred{}) {
  Look seen;
  Clock::time_point since = Clock::now();
  bool told = false;
  while (!take()) {
    const Look now = look(lock_);
    if (!now.exists) continue;  // released since: try again at once
    const Owner owner = Owner::parse(now.content);
    if (options_.interrupt && options_.interrupt->load())
      throw std::runtime_error("interrupted while waiting for '" + lock_.string() + "' (held by " +
                               owner.describe() + ")");
    if (!now.same(seen)) {  // a heartbeat (or a new owner): the stale clock starts again
      seen = now;
      since = Clock::now();
    }
    if (!told && options_.on_wait) options_.on_wait(owner.describe());
    told = true;
    std::string why;
    if (owner.gone_here())
      why = "its process has ended";
    else if (Clock::now() - since >= options_.stale) {
      char text[80];
      std::snprintf(text, sizeof text, "its lock has not been refreshed for %.1f s",
                    std::chrono::duration<double>(options_.stale).count());
      why = text;
    }
    if (!why.empty()) {
      // Rename it aside first: of two waiters that both judged it stale, one renames it; the
      // other then finds no file, or a new owner's, which it puts back.
      const fs::path aside = lock_.string() + ".stale." + token_;
      if (::rename(lock_.c_str(), aside.c_str()) == 0) {
        const Look moved = look(aside);
        if (moved.content == now.content) {
          if (options_.on_take_over) options_.on_take_over(owner.describe(), why);
        } else if (::link(aside.c_str(), lock_.c_str()) != 0) {
          std::fprintf(stderr, "warning: cannot restore the lock '%s': %s\n", lock_.c_str(),
                       std::strerror(errno));
        }
        ::unlink(aside.c_str());
      }
      continue;
    }
    std::this_thread::sleep_for(options_.poll);
  }
}

std::unique_ptr<CacheLock> CacheLock::try_take(fs::path entry, CacheLockOptions options) {
  std::unique_ptr<CacheLock> lock(new CacheLock(std::move(entry), std::move(options), Deferred{}));
  if (!lock->take()) return nullptr;
  return lock;
}

bool CacheLock::take() {
  content_ = "host=" + host_name() + " boot=" + boot_id() + " pid=" + std::to_string(::getpid()) +
             " start=" + start_time(::getpid()) + " since=" + utc_now() + " token=" + token_ + "\n";
  const fs::path mine = lock_.string() + "." + token_;
  const int fd = ::open(mine.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error("cannot create the lock file '" + mine.string() +
                             "': " + std::strerror(errno));
  const bool written =
      ::write(fd, content_.data(), content_.size()) == static_cast<ssize_t>(content_.size());
  if (::close(fd) != 0 || !written) {
    ::unlink(mine.c_str());
    throw std::runtime_error("cannot write the lock file '" + mine.string() + "'");
  }
  // The link count, not link()'s result, says who won: over NFS a retried link() can report
  // EEXIST for a link it made.
  const int linked = ::link(mine.c_str(), lock_.c_str()) == 0 ? 0 : errno;
  struct stat st {};
  const bool won = ::stat(mine.c_str(), &st) == 0 && st.st_nlink == 2;
  ::unlink(mine.c_str());
  if (!won && linked != 0 && linked != EEXIST)
    throw std::runtime_error("cannot create the lock '" + lock_.string() +
                             "': " + std::strerror(linked));
  if (won) beat_ = std::thread([this] { heartbeat(); });
  return won;
}

void CacheLock::heartbeat() {
  std::unique_lock<std::mutex> guard(mutex_);
  int misses = 0;
  while (!wake_.wait_for(guard, options_.heartbeat, [this] { return stop_; })) {
    // A waiter may have it renamed aside for a moment while it checks it; twice is a takeover.
    const bool ours = look(lock_, true).content == content_;
    misses = ours ? 0 : misses + 1;
    if (misses == 2 && !lost_.exchange(true))
      std::fprintf(stderr, "warning: another run took the lock '%s' from this one\n",
                   lock_.c_str());
  }
}

CacheLock::~CacheLock() {
  if (!beat_.joinable()) return;  // never owned
  {
    std::lock_guard<std::mutex> guard(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  beat_.join();
  if (look(lock_).content == content_) ::unlink(lock_.c_str());
}

namespace {

void remove_matching(const fs::path& dir,
                     const std::function<bool(const std::string&)>& temporary) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (temporary(e.path().filename().string())) fs::remove(e.path(), ec);
}

}  // namespace

void CacheLock::remove_temporaries(const fs::path& file) const {
  const std::string prefix = file.filename().string() + ".tmp";
  remove_matching(
      file.has_parent_path() ? file.parent_path() : fs::path("."),
      [&](const std::string& name) { return name.compare(0, prefix.size(), prefix) == 0; });
}

void CacheLock::remove_temporaries_in(const fs::path& dir) const {
  remove_matching(dir,
                  [](const std::string& name) { return name.find(".tmp") != std::string::npos; });
}

std::unique_ptr<CacheLock> lock_unless_made(const fs::path& file, const std::string& stage,
                                            const std::function<bool()>& made,
                                            const std::atomic<bool>* interrupt) {
  if (made()) return nullptr;
  CacheLockOptions o;
  o.interrupt = interrupt;
  const std::string name = stage + " " + file.filename().string();
  o.on_wait = [name](const std::string& owner) {
    std::fprintf(stderr, "%s: waiting for another run that is making it (%s)\n", name.c_str(),
                 owner.c_str());
  };
  o.on_take_over = [name](const std::string& owner, const std::string& why) {
    std::fprintf(stderr, "%s: taking over from %s: %s\n", name.c_str(), owner.c_str(), why.c_str());
  };
  auto lock = std::make_unique<CacheLock>(file, std::move(o));
  if (made()) return nullptr;
  return lock;
}

}  // namespace tess::experiment
