// The golden test runner. Each case runs in a child process of the tessera executable, from the
// case's folder, with output captured through pipes and a time limit.
#include "golden.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace tess::cli {

namespace fs = std::filesystem;

namespace {

constexpr int kTimeoutSeconds = 120;

struct Outcome {
  int exit_code = 0;
  std::string out, err;
  bool timed_out = false;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Outcome spawn(const std::vector<std::string>& argv, const fs::path& dir, const fs::path& input) {
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0) throw std::runtime_error("pipe failed");
  pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(127);
    int in_fd = open(input.empty() ? "/dev/null" : input.c_str(), O_RDONLY);
    if (in_fd < 0) _exit(127);
    dup2(in_fd, 0);
    dup2(out_pipe[1], 1);
    dup2(err_pipe[1], 2);
    close(out_pipe[0]);
    close(err_pipe[0]);
    setenv("TESSERA_GOLDEN", "1", 1);  // no progress lines, no timing
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  Outcome o;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&o.out, &o.err};
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kTimeoutSeconds);
  int open_fds = 2;
  while (open_fds > 0) {
    int left = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                    deadline - std::chrono::steady_clock::now())
                                    .count());
    if (left <= 0) {
      kill(pid, SIGKILL);
      o.timed_out = true;
      break;
    }
    if (poll(fds, 2, left) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP))) continue;
      char buf[65536];
      ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, static_cast<size_t>(n));
      } else {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) close(f.fd);
  int status = 0;
  waitpid(pid, &status, 0);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

std::string render(const Outcome& o) {
  std::string s = "exit: " + std::to_string(o.exit_code) + "\n--- stdout\n" + o.out;
  if (!o.out.empty() && o.out.back() != '\n') s += "\n(no newline at end)\n";
  s += "--- stderr\n" + o.err;
  if (!o.err.empty() && o.err.back() != '\n') s += "\n(no newline at end)\n";
  return s;
}

// The first line where expected and actual differ, for the failure message.
std::string first_difference(const std::string& expected, const std::string& actual) {
  std::istringstream e(expected), a(actual);
  std::string le, la;
  for (int line = 1;; ++line) {
    bool ge = static_cast<bool>(std::getline(e, le)), ga = static_cast<bool>(std::getline(a, la));
    if (!ge && !ga) return "";
    if (!ge || !ga || le != la)
      return "  line " + std::to_string(line) + ":\n    expected: " + (ge ? le : "(end)") +
             "\n    actual:   " + (ga ? la : "(end)") + "\n";
  }
}

// `# args: a b c` and `# command: check` directives in a case's leading comment lines.
void directives(const fs::path& file, std::vector<std::string>& extra, std::string& command) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    if (line.rfind("# args:", 0) == 0) {
      std::istringstream words(line.substr(7));
      std::string w;
      while (words >> w) extra.push_back(w);
    } else if (line.rfind("# command:", 0) == 0) {
      std::istringstream words(line.substr(10));
      words >> command;
    }
  }
}

std::vector<fs::path> collect(const std::vector<std::string>& paths) {
  std::vector<fs::path> cases;
  for (const std::string& p : paths) {
    if (fs::is_directory(p)) {
      for (auto& entry : fs::recursive_directory_iterator(p)) {
        auto ext = entry.path().extension();
        if (entry.is_regular_file() && (ext == ".tess" || ext == ".repl")) {
          // Helper modules imported by cases live in folders named lib/.
          if (entry.path().parent_path().filename() == "lib") continue;
          cases.push_back(entry.path());
        }
      }
    } else {
      cases.push_back(p);
    }
  }
  std::sort(cases.begin(), cases.end());
  return cases;
}

}  // namespace

int run_golden(const std::string& tessera, const std::vector<std::string>& paths, bool update) {
  std::vector<fs::path> cases = collect(paths);
  int passed = 0, failed = 0;
  for (const fs::path& c : cases) {
    if (!fs::exists(c)) {
      std::cout << "FAIL " << c.string() << ": no such file\n";
      ++failed;
      continue;
    }
    fs::path abs = fs::absolute(c);
    std::vector<std::string> extra;
    std::string command = c.extension() == ".repl" ? "repl" : "run";
    directives(abs, extra, command);
    std::vector<std::string> argv = {tessera, command};
    fs::path input;
    if (command == "repl")
      input = abs;
    else if (command != "-e")
      argv.push_back(abs.filename().string());
    // Experiments write under --out: each run case gets a fresh folder, so no case sees another's
    // cache.
    fs::path out_dir;
    if (command == "run") {
      out_dir = fs::temp_directory_path() / ("tessera-golden-" + std::to_string(::getpid()) + "-" +
                                             std::to_string(passed + failed));
      argv.insert(argv.end(), {"--out", out_dir.string()});
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    Outcome o = spawn(argv, abs.parent_path(), input);
    if (!out_dir.empty()) fs::remove_all(out_dir);
    fs::path expect_path = abs;
    expect_path.replace_extension(".expect");
    std::string actual = render(o);
    if (o.timed_out) {
      std::cout << "FAIL " << c.string() << ": timed out after " << kTimeoutSeconds << " s\n";
      ++failed;
      continue;
    }
    if (update) {
      std::ofstream(expect_path, std::ios::binary) << actual;
      std::cout << "UPDATED " << c.string() << "\n";
      ++passed;
      continue;
    }
    if (!fs::exists(expect_path)) {
      std::cout << "FAIL " << c.string() << ": no " << expect_path.filename().string()
                << " (run with --update to create it)\n";
      ++failed;
      continue;
    }
    std::string expected = slurp(expect_path);
    if (expected == actual) {
      ++passed;
      std::cout << "PASS " << c.string() << "\n";
    } else {
      ++failed;
      std::cout << "FAIL " << c.string() << "\n" << first_difference(expected, actual);
    }
  }
  std::cout << passed << " passed, " << failed << " failed\n";
  return failed == 0 ? 0 : 1;
}

}  // namespace tess::cli
