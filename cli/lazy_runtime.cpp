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
};

// Generated at build time by tessera_builtin_table from the heavy half's own definitions.
const StubEntry kHeavyBuiltins[] = {
#include "heavy_builtins.inc"
};

using InstallFn = void (*)(lang::Interpreter&);

std::mutex module_mutex;
InstallFn module_install = nullptr;

InstallFn open_module(const std::string& path) {
  std::lock_guard<std::mutex> lock(module_mutex);
  if (module_install) return module_install;
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle)
    throw lang::Error(std::string("cannot load tessera's runtime module: ") + dlerror() +
                      " (it is built beside the executable by `cmake --build build --target tessera`)");
  // Ipopt's MUMPS calls the system BLAS on tiny matrices, where OpenBLAS's threads (when it is
  // the BLAS installed) only cost time; parallelism comes from worker processes instead.
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(dlsym(handle, "openblas_set_num_threads"))) set(1);
  auto fn = reinterpret_cast<InstallFn>(dlsym(handle, "tessera_install_heavy"));
  if (!fn) throw lang::Error(path + " is not tessera's runtime module (no tessera_install_heavy)");
  module_install = fn;
  return fn;
}

// A heavy builtin before its module is installed in this interpreter. Globals bound before the
// load keep pointing here, so it forwards to the real builtin on every call.
struct LazyBuiltin {
  std::string name;
  std::string module_path;

  lang::Value operator()(lang::Interpreter& in, lang::CallArgs& args) const {
    auto current = in.find_builtin(name);
    if (current->fn.target<LazyBuiltin>()) {
      open_module(module_path)(in);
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
    in.define(e.group, signature, e.doc, LazyBuiltin{name, module_path});
  }
}

bool runtime_module_loaded() {
  std::lock_guard<std::mutex> lock(module_mutex);
  return module_install != nullptr;
}

}  // namespace tess::cli
