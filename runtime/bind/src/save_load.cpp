// save(x, path) and load(path) for the experiment values: datasets (HDF5), policies
// (checkpoint + JSON sidecar) and results (JSON); every file is written atomically.

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tess/base/atomic_file.hpp"
#include "tess/design/output.hpp"
#include "tess/runtime/dataset_value.hpp"
#include "tess/runtime/policy_value.hpp"
#include "tess/runtime/result_value.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
namespace fs = std::filesystem;

namespace {

bool starts_with_bytes(const std::string& path, std::string_view magic) {
  std::ifstream in(path, std::ios::binary);
  std::string head(magic.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in && head == magic;
}

void copy_atomically(const std::string& from, const std::string& to) {
  base::TempFile tmp(to);
  fs::copy_file(from, tmp.temp(), fs::copy_options::overwrite_existing);
  if (const std::error_code ec = tmp.commit())
    throw fs::filesystem_error("cannot rename", tmp.temp(), to, ec);
}

}  // namespace

void define_save_load_builtins(Interpreter& in) {
  in.define("experiments", "save(x, path)",
            "Writes a dataset, policy or result to a file; returns the path.",
            [](Interpreter&, CallArgs& a) {
              a.expect_count(2, 2);
              const Value& x = a.get(0, "x");
              const std::string path = a.get_string(1, "path");
              auto* native = x.type() == Type::Native ? x.as<lang::NativeObject>() : nullptr;
              guarded("save", [&] {
                if (auto* d = dynamic_cast<DatasetValue*>(native))
                  copy_atomically(d->data->path(), path);
                else if (auto* p = dynamic_cast<PolicyValue*>(native))
                  save_policy_value(*p, path);
                else if (auto* r = dynamic_cast<ResultValue*>(native))
                  design::write_text_file(path, to_json(r->data) + "\n");
                else
                  a.type_error("x", "a dataset, a policy or a result", x);
                return 0;
              });
              return lang::make_string(path);
            });
  in.define("experiments", "load(path)",
            "Opens a dataset (HDF5), a policy checkpoint or a result (JSON) by its content.",
            [](Interpreter&, CallArgs& a) {
              a.expect_count(1, 1);
              const std::string path = a.get_string(0, "path");
              if (!fs::exists(path)) throw lang::Error("load(): no file '" + path + "'");
              if (starts_with_bytes(path, "\x89HDF\r\n\x1a\n")) return open_dataset(path);
              if (starts_with_bytes(path, std::string_view("TESSPOL\0", 8)))
                return load_policy_value(path);
              if (starts_with_bytes(path, "{")) {
                std::ifstream file(path);
                std::stringstream text;
                text << file.rdbuf();
                return lang::make_native<ResultValue>(
                    guarded("load", [&] { return result_from_json(text.str(), path); }));
              }
              throw lang::Error("load(): '" + path +
                                "' is not a dataset, a policy checkpoint or a result");
            });
}

}  // namespace tess::runtime
