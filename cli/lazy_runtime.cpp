#include "lazy_runtime.hpp"

#include <dlfcn.h>

#include <mutex>

#include "tess/runtime/install.hpp"

namespace tess::cli {
namespace {

struct StubEntry {
  const char* group;
  const char* signature;
  const char* doc;
  bool takes_deferred;
};

// Generated at build time by tessera_builtin_table from the heavy half's own definitions.
const StubEntry kHeavyBuiltins[] = {
#include "heavy_builtins.inc"
};

std::mutex module_mutex;
void* module_handle = nullptr;

// The module's entry point `name`, opening the module on first use.
void* module_entry(const std::string& path, const char* name) {
  std::lock_guard<std::mutex> lock(module_mutex);
  if (!module_handle) {
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle)
      throw lang::Error(
          std::string("cannot load tessera's runtime module: ") + dlerror() +
          " (it is built beside the executable by `cmake --build build --target tessera`)");
    // Ipopt's MUMPS calls the system BLAS on tiny matrices, where OpenBLAS's threads (when it is
    // the BLAS installed) only cost time; parallelism comes from worker processes instead.
    using SetThreads = void (*)(int);
    if (auto set = reinterpret_cast<SetThreads>(dlsym(handle, "openblas_set_num_threads"))) set(1);
    module_handle = handle;
  }
  void* entry = dlsym(module_handle, name);
  if (!entry) throw lang::Error(path + " is not tessera's runtime module (no " + name + ")");
  return entry;
}

// A heavy builtin before its module is installed in this interpreter. Globals bound before the
// load keep pointing here, so it forwards to the real builtin on every call.
struct LazyBuiltin {
  std::string name;
  std::string module_path;

  lang::Value operator()(lang::Interpreter& in, lang::CallArgs& args) const {
    auto current = in.find_builtin(name);
    if (current->fn.target<LazyBuiltin>()) {
      using Install = void (*)(lang::Interpreter&);
      reinterpret_cast<Install>(module_entry(module_path, "tessera_install_heavy"))(in);
      current = in.find_builtin(name);
    }
    return current->fn(in, args);
  }
};

}  // namespace

void install_lazy_runtime(lang::Interpreter& in, std::string module_path) {
  runtime::install_light(in);
  for (const StubEntry& e : kHeavyBuiltins) {
    std::string signature = e.signature;
    std::string name = signature.substr(0, signature.find('('));
    in.define(lang::Builtin{name, signature, e.doc, LazyBuiltin{name, module_path}, e.group,
                            e.takes_deferred});
  }
}

void run_stage(const std::string& module_path, const std::string& spec, const std::string& out_dir,
               int jobs) {
  using RunStage = void (*)(const std::string&, const std::string&, int);
  reinterpret_cast<RunStage>(module_entry(module_path, "tessera_run_stage"))(spec, out_dir, jobs);
}

}  // namespace tess::cli
