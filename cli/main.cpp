// The tessera command line: run, -e, repl, check, test, docs, --help, --version.
// Exit codes: 0 success, 1 script error, 2 usage error.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "golden.hpp"
#include "lazy_runtime.hpp"
#include "reference.hpp"
#include "tess/lang/interpreter.hpp"
#include "tess/lang/repl.hpp"

namespace {

using tess::lang::Interpreter;

const char* kUsage =
    "usage: tessera [command] [options]\n"
    "\n"
    "commands:\n"
    "  run FILE [--seed N] [--out DIR] [--jobs N] [--set NAME=VALUE]...\n"
    "           [--executor local|slurm|inline] [--slurm \"SBATCH OPTIONS\"]\n"
    "                                               run a script (param(NAME, default) reads "
    "--set)\n"
    "  plan FILE [run's options] [--cores N]... [--calibrate]\n"
    "                                               the stage graph and its cost; runs nothing "
    "costly\n"
    "  -e CODE                                      run CODE as a script\n"
    "  repl                                         interactive session (the default on a "
    "terminal)\n"
    "  check FILE...                                parse and check names without running\n"
    "  test [DIR|FILE...] [--update]                run golden script tests (default "
    "tests/golden)\n"
    "  docs                                         print the builtin reference (Markdown)\n"
    "  --help, --version\n";

int usage_error(const std::string& message) {
  std::cerr << "tessera: " << message << "\n" << kUsage;
  return 2;
}

void on_interrupt(int) {
  // A second Ctrl-C while the first is still pending ends the process.
  if (Interpreter::interrupt_requested.exchange(true)) _exit(130);
}

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking read returns, so the REPL sees the interrupt
  sigaction(SIGINT, &sa, nullptr);
}

std::string executable_dir(const char* argv0) {
  std::error_code ec;
  auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) self = std::filesystem::absolute(argv0);
  return self.parent_path().string();
}

tess::lang::Options base_options() {
  tess::lang::Options o;
  if (const char* dir = std::getenv("TESSERA_STDLIB")) o.stdlib_dirs.push_back(dir);
  o.stdlib_dirs.push_back(TESS_STDLIB_DIR);
  if (const char* path = std::getenv("TESS_PATH")) {
    std::string dirs = path;
    for (size_t start = 0, end; start <= dirs.size(); start = end + 1) {
      end = std::min(dirs.find(':', start), dirs.size());
      if (end > start) o.module_dirs.push_back(dirs.substr(start, end - start));
    }
  }
  return o;
}

std::string runtime_module_path;  // tessera_runtime.so beside the executable

std::unique_ptr<Interpreter> make_interpreter(tess::lang::Options o) {
  auto in = std::make_unique<Interpreter>(std::move(o));
  tess::cli::install_lazy_runtime(*in, runtime_module_path);
  return in;
}

int report(const tess::lang::ScriptError& e) {
  std::cout.flush();
  std::cerr << e.formatted();
  return 1;
}

int plan_command(tess::lang::Options o, const std::string& file, bool calibrate);

// run FILE [options], and plan FILE [the same options] [--cores N]... [--calibrate].
int run_command(const std::vector<std::string>& args) {
  const bool plan = args[0] == "plan";
  bool calibrate = false;
  tess::lang::Options o = base_options();
  std::string file;
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> const std::string& {
      if (i + 1 >= args.size()) throw std::invalid_argument(std::string(flag) + " needs a value");
      return args[++i];
    };
    size_t used = 0;
    try {
      if (a == "--seed") {
        const std::string& text = value("--seed");
        o.seed = std::stoll(text, &used);
        if (used != text.size()) throw std::invalid_argument(a);
        if (o.seed < 0) return usage_error("--seed must be 0 or more, got " + text);
      } else if (a == "--out")
        o.out_dir = value("--out");
      else if (a == "--jobs") {
        const std::string& text = value("--jobs");
        o.jobs = std::stoi(text, &used);
        if (used != text.size()) throw std::invalid_argument(a);
        if (o.jobs < 1) return usage_error("--jobs must be 1 or more, got " + text);
      } else if (a == "--executor") {
        o.executor = value("--executor");
        if (o.executor != "local" && o.executor != "slurm" && o.executor != "inline")
          return usage_error("--executor must be local, slurm or inline, got '" + o.executor + "'");
      } else if (a == "--slurm")
        o.slurm = value("--slurm");
      else if (plan && a == "--cores") {
        const std::string& text = value("--cores");
        o.plan_cores.push_back(std::stoi(text, &used));
        if (used != text.size()) throw std::invalid_argument(a);
        if (o.plan_cores.back() < 1) return usage_error("--cores must be 1 or more, got " + text);
      } else if (plan && a == "--calibrate")
        calibrate = true;
      else if (a == "--set") {
        const std::string& kv = value("--set");
        size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          return usage_error("--set needs NAME=VALUE, got '" + kv + "'");
        o.params[kv.substr(0, eq)] = kv.substr(eq + 1);
      } else if (!a.empty() && a[0] == '-')
        return usage_error("unknown option '" + a + "' for " + args[0]);
      else if (file.empty())
        file = a;
      else
        return usage_error(args[0] + " takes one script, got '" + file + "' and '" + a + "'");
    } catch (const std::invalid_argument& e) {
      return usage_error(std::string(e.what()).find("needs") != std::string::npos
                             ? e.what()
                             : "option " + a + " needs a number");
    } catch (const std::out_of_range&) {
      return usage_error("option " + a + ": number out of range");
    }
  }
  if (file.empty()) return usage_error(args[0] + " needs a script file");
  if (!o.slurm.empty() && o.executor != "slurm")
    return usage_error("--slurm gives sbatch options: it needs --executor slurm");
  if (plan) return plan_command(o, file, calibrate);
  auto in = make_interpreter(o);
  try {
    in->run_file(file);
  } catch (const tess::lang::ScriptError& e) {
    return report(e);
  }
  return 0;
}

// tessera plan: the script runs with its stage calls recorded (stage_plan.hpp) and its own output
// hidden; the plan is printed when the interpreter goes. With --calibrate, a shrunk run of every
// stage call into <out>/calibration comes first.
int plan_command(tess::lang::Options o, const std::string& file, bool calibrate) {
  // Runs the script with its output hidden; a script that stops (for example where it reads
  // what a stage not made would give) ends the pass with a note, not a failure.
  auto pass = [&](const tess::lang::Options& options, const char* note) {
    std::ostream hidden(nullptr);
    auto in = make_interpreter(options);
    in->set_out(&hidden);
    try {
      in->run_file(file);
    } catch (const tess::lang::ScriptError& e) {
      std::cerr << "note: " << note << " where the script stopped:\n";
      report(e);
    }
  };  // the plan is printed as its interpreter goes
  if (calibrate) {
    tess::lang::Options c = o;
    c.executor = "calibrate";
    c.out_dir = (std::filesystem::path(o.out_dir) / "calibration").string();
    pass(c, "the calibration stops");
  }
  o.executor = "plan";
  pass(o, "the plan lists the stages up to");
  return 0;
}

int check_command(const std::vector<std::string>& args) {
  if (args.size() < 2) return usage_error("check needs a script file");
  auto in = make_interpreter(base_options());
  int status = 0;
  for (size_t i = 1; i < args.size(); ++i) {
    auto diagnostics = in->check_file(args[i]);
    for (const auto& d : diagnostics) std::cerr << tess::lang::format(d);
    if (!diagnostics.empty()) status = 1;
  }
  return status;
}

// tessera stage SPEC [--out DIR] [--jobs N]: runs one stage from its spec file and writes its
// output file (the worker command of cluster executors; not listed in the usage). --out is where
// its stages.csv would go; --jobs its worker processes (default 1).
int stage_command(const std::vector<std::string>& args) {
  std::string spec, out_dir = "out";
  int jobs = 1;
  for (size_t i = 1; i < args.size(); ++i) {
    if ((args[i] == "--out" || args[i] == "--jobs") && i + 1 < args.size()) {
      const std::string& value = args[++i];
      if (args[i - 1] == "--out") {
        out_dir = value;
        continue;
      }
      size_t used = 0;
      try {
        jobs = std::stoi(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || jobs < 1)
        return usage_error("--jobs must be 1 or more, got " + value);
    } else if (!args[i].empty() && args[i][0] == '-') {
      return usage_error("unknown option '" + args[i] + "' for stage");
    } else if (spec.empty()) {
      spec = args[i];
    } else {
      return usage_error("stage takes one spec file, got '" + spec + "' and '" + args[i] + "'");
    }
  }
  if (spec.empty()) return usage_error("stage needs a spec file");
  try {
    tess::cli::run_stage(runtime_module_path, spec, out_dir, jobs);
  } catch (const std::exception& e) {
    std::cout.flush();
    std::cerr << "tessera stage: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

int real_main(std::vector<std::string> args, const std::string& exe_dir) {
  install_interrupt_handler();
  runtime_module_path = exe_dir + "/tessera_runtime.so";
  if (args.empty()) args.push_back(isatty(STDIN_FILENO) ? "repl" : "repl");
  const std::string& cmd = args[0];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (cmd == "--version") {
    std::cout << "tessera " << TESS_VERSION << "\n";
    return 0;
  }
  if (cmd == "run" || cmd == "plan") return run_command(args);
  if (cmd == "-e") {
    if (args.size() != 2) return usage_error("-e takes one argument, the code");
    auto in = make_interpreter(base_options());
    try {
      in->run_text("<-e>", args[1]);
    } catch (const tess::lang::ScriptError& e) {
      return report(e);
    }
    return 0;
  }
  if (cmd == "repl") {
    if (args.size() != 1) return usage_error("repl takes no arguments");
    auto in = make_interpreter(base_options());
    tess::lang::ReplOptions ro;
    if (const char* home = std::getenv("HOME"))
      ro.history_file = std::string(home) + "/.tessera_history";
    return tess::lang::run_repl(*in, ro);
  }
  if (cmd == "check") return check_command(args);
  if (cmd == "stage") return stage_command(args);
  if (cmd == "test") {
    std::vector<std::string> paths;
    bool update = false;
    for (size_t i = 1; i < args.size(); ++i) {
      if (args[i] == "--update")
        update = true;
      else if (args[i][0] == '-')
        return usage_error("unknown option '" + args[i] + "' for test");
      else
        paths.push_back(args[i]);
    }
    if (paths.empty()) paths.push_back("tests/golden");
    return tess::cli::run_golden(exe_dir + "/tessera", paths, update);
  }
  if (cmd == "docs") {
    auto in = make_interpreter(base_options());
    std::cout << tess::cli::builtin_reference(*in);
    return 0;
  }
  if (std::filesystem::path(cmd).extension() == ".tess") return run_command({"run", cmd});
  return usage_error("unknown command '" + cmd + "'");
}

struct MainArgs {
  std::vector<std::string> args;
  std::string exe_dir;
  int status = 0;
};

void* main_thread(void* p) {
  auto* m = static_cast<MainArgs*>(p);
  m->status = real_main(m->args, m->exe_dir);
  return nullptr;
}

}  // namespace

// Scripts recurse; evaluation runs on a thread with a large stack so that the interpreter's own
// depth limit, not the C++ stack, decides when recursion is too deep.
int main(int argc, char** argv) {
  MainArgs m;
  m.args.assign(argv + 1, argv + argc);
  m.exe_dir = executable_dir(argv[0]);
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, size_t{1} << 30);
  pthread_t thread;
  if (pthread_create(&thread, &attr, main_thread, &m) != 0) {
    main_thread(&m);
  } else {
    pthread_join(thread, nullptr);
  }
  pthread_attr_destroy(&attr);
  std::cout.flush();
  return m.status;
}
