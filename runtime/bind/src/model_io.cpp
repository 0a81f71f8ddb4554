// The coverage model's file (JSON, "tessera-coverage-model-1", written atomically), and save /
// load extended to it: they hand every other value to the save and load defined before them.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tess/design/output.hpp"
#include "tess/runtime/advisor_results.hpp"
#include "tess/runtime/task_value.hpp"

namespace tess::runtime {

using lang::CallArgs;
using lang::Interpreter;
using lang::Type;
using lang::Value;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "tessera-coverage-model-1";

bool looks_like_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(256, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  return !head.empty() && head[0] == '{' && head.find(kFormat) != std::string::npos;
}

double finite(const json& j, const char* what) {
  double x = j.get<double>();
  if (!std::isfinite(x)) throw std::runtime_error(std::string(what) + " is not a finite number");
  return x;
}

// A model whose features are an older tessera's: not damaged, but it must be fitted again.
struct OlderModel : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

std::string model_to_json(const design::CoverageModel& m) {
  const size_t F = m.weights.size();
  // Ordered, so that "format" comes first and a damaged file is still recognised by its head.
  nlohmann::ordered_json cov = nlohmann::ordered_json::array();
  for (size_t i = 0; i < F; ++i)
    cov.push_back(std::vector<double>(m.covariance.begin() + static_cast<long>(i * F),
                                      m.covariance.begin() + static_cast<long>((i + 1) * F)));
  nlohmann::ordered_json j{{"format", kFormat},
                           {"factors", m.factors},
                           {"features", m.names},
                           {"weights", m.weights},
                           {"observed", m.observed},
                           {"covariance", cov},
                           {"ridge", m.ridge},
                           {"run_spread", m.run_spread},
                           {"sets", m.sets},
                           {"tuples", m.tuples},
                           {"episodes", m.episodes},
                           {"successes", m.successes},
                           {"log_likelihood", m.log_likelihood},
                           {"iterations", m.iterations}};
  return j.dump(1);
}

design::CoverageModel model_from_json(const std::string& text, const std::string& path) {
  try {
    json j = json::parse(text);
    if (j.at("format") != kFormat)
      throw std::runtime_error("its format is not " + std::string(kFormat));
    design::CoverageModel m;
    m.factors = j.at("factors").get<std::vector<std::string>>();
    if (m.factors.size() < 2) throw std::runtime_error("it names fewer than two factors");
    m.names = j.at("features").get<std::vector<std::string>>();
    if (const auto expected = design::feature_names(m.factors); m.names != expected) {
      std::string missing;
      for (const std::string& n : expected)
        if (std::find(m.names.begin(), m.names.end(), n) == m.names.end())
          missing += (missing.empty() ? "" : ", ") + n;
      if (missing.empty()) throw std::runtime_error("its features are not those of its factors");
      throw OlderModel("lacks the feature(s) " + missing);
    }
    const size_t F = m.names.size();
    for (const json& w : j.at("weights")) m.weights.push_back(finite(w, "a weight"));
    if (m.weights.size() != F)
      throw std::runtime_error("it has " + std::to_string(m.weights.size()) + " weights for " +
                               std::to_string(F) + " features");
    // Models saved before it was recorded: every feature counts as held by the data.
    m.observed = j.contains("observed") ? j.at("observed").get<std::vector<bool>>()
                                        : std::vector<bool>(F, true);
    if (m.observed.size() != F)
      throw std::runtime_error("it marks " + std::to_string(m.observed.size()) +
                               " features observed or not, for " + std::to_string(F) + " features");
    const json& cov = j.at("covariance");
    if (!cov.is_array() || cov.size() != F)
      throw std::runtime_error("its covariance is not " + std::to_string(F) + " x " +
                               std::to_string(F));
    for (const json& row : cov) {
      if (!row.is_array() || row.size() != F)
        throw std::runtime_error("its covariance is not " + std::to_string(F) + " x " +
                                 std::to_string(F));
      for (const json& x : row) m.covariance.push_back(finite(x, "a covariance entry"));
    }
    for (size_t i = 0; i < F; ++i)
      if (m.covariance[i * F + i] < 0)
        throw std::runtime_error("its covariance has a negative variance");
    m.ridge = finite(j.at("ridge"), "ridge");
    // Models saved before it was estimated have none: their intervals hold the weights' only.
    if (j.contains("run_spread")) m.run_spread = finite(j.at("run_spread"), "run_spread");
    if (m.run_spread < 0) throw std::runtime_error("its run_spread is negative");
    m.sets = j.at("sets");
    m.tuples = j.at("tuples");
    m.episodes = j.at("episodes");
    m.successes = j.at("successes");
    m.log_likelihood = finite(j.at("log_likelihood"), "log_likelihood");
    m.iterations = j.at("iterations");
    return m;
  } catch (const OlderModel& e) {
    throw std::runtime_error("coverage model '" + path + "' was saved by an older tessera: it " +
                             e.what() + "; fit the model again and save it");
  } catch (const std::exception& e) {
    throw std::runtime_error("coverage model '" + path + "' is damaged (" + e.what() +
                             "); fit the model again and save it");
  }
}

void define_model_save_load(Interpreter& in) {
  auto old_save = in.find_builtin("save"), old_load = in.find_builtin("load");
  in.define("experiments", "save(x, path)",
            "Writes a dataset, policy, result or coverage model to a file; returns the path.",
            [old_save](Interpreter& in, CallArgs& a) {
              const Value* x = a.find(0, "x");
              auto* m = x && x->type() == Type::Native
                            ? dynamic_cast<ModelValue*>(x->as<lang::NativeObject>())
                            : nullptr;
              if (!m) return old_save->fn(in, a);
              a.expect_count(2, 2);
              const std::string path = a.get_string(1, "path");
              guarded("save", [&] {
                design::write_text_file(path, model_to_json(m->model) + "\n");
                return 0;
              });
              return lang::make_string(path);
            });
  in.define("experiments", "load(path)",
            "Opens a dataset (HDF5), a policy checkpoint, a result or a coverage model (JSON) by "
            "its content.",
            [old_load](Interpreter& in, CallArgs& a) {
              a.expect_count(1, 1);
              const std::string path = a.get_string(0, "path");
              if (!std::filesystem::is_regular_file(path) || !looks_like_model(path))
                return old_load->fn(in, a);
              std::ifstream file(path);
              std::stringstream text;
              text << file.rdbuf();
              return lang::make_native<ModelValue>(
                  guarded("load", [&] { return model_from_json(text.str(), path); }));
            });
}

}  // namespace tess::runtime
