// The evaluate stage: the oracle or each policy over every test tuple, summed into a result.
#include "tess/experiment/evaluation.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "oracle_agent.hpp"
#include "tess/design/output.hpp"
#include "tess/experiment/cache_lock.hpp"
#include "tess/experiment/slurm.hpp"
#include "tess/experiment/stage.hpp"
#include "tess/nn/checkpoint.hpp"

namespace tess::experiment {

using nlohmann::json;
namespace fs = std::filesystem;

std::string describe(const Evaluation& e) {
  json policy_keys = json::array();
  if (e.policies.empty()) policy_keys.push_back("oracle");
  for (const PolicyInput& p : e.policies) policy_keys.push_back(p.key);
  json tuples = json::array();
  for (const EvalTuple& t : e.spec.tuples) tuples.push_back({t.levels, t.in_train});
  json d = {{"policies", policy_keys}, {"task", e.base.task},  {"tuples", tuples},
            {"trials", e.spec.trials}, {"seed", e.spec.seed},  {"horizon", e.spec.horizon},
            {"videos", e.spec.videos}, {"label", e.base.label}};
  const AgentOptions defaults;
  if (e.agent.execute != defaults.execute) d["execute"] = e.agent.execute;
  if (e.agent.sample.steps != defaults.sample.steps) d["sample_steps"] = e.agent.sample.steps;
  if (e.agent.sample.guidance != defaults.sample.guidance) d["guidance"] = e.agent.sample.guidance;
  if (e.agent.ensemble != defaults.ensemble) d["ensemble"] = e.agent.ensemble;
  if (e.agent.obs_noise != defaults.obs_noise) d["obs_noise"] = e.agent.obs_noise;
  if (e.agent.obs_jitter != defaults.obs_jitter) d["obs_jitter"] = e.agent.obs_jitter;
  return d.dump();
}

ResultData run_evaluation(const Evaluation& e, const fs::path& output, int jobs) {
  EvalSpec spec = e.spec;
  spec.jobs = jobs;
  if (spec.videos > 0) fs::create_directories(spec.video_dir);
  ResultData out = e.base;
  if (e.policies.empty()) {
    std::map<std::vector<int>, sim::Task> tasks;
    for (const auto& t : spec.tuples) tasks[t.instruction] = t.task;
    auto make = [&] { return std::unique_ptr<Agent>(new OracleAgent(spec.scene, tasks)); };
    out.runs.push_back(add_run(out, evaluate(make, spec)));
  }
  for (const PolicyInput& p : e.policies) {
    std::shared_ptr<const nn::Policy> policy = p.loaded;
    if (!policy) policy = std::make_shared<const nn::Policy>(nn::load_policy(p.path));
    auto make = [&policy, &e] { return policy_agent(*policy, e.agent); };
    out.runs.push_back(add_run(out, evaluate(make, spec)));
  }
  finish(out);
  design::write_text_file(output.string(), to_json(out) + "\n");
  return out;
}

ResultData evaluation_result(const StageContext& context, Evaluation e) {
  const Stage stage = make_stage(std::move(e), context);
  const Evaluation& ev = std::get<Evaluation>(stage.inputs);
  const fs::path& path = stage.output;
  const StageTimer timer(context, "evaluate", path);
  if (context.dry_run && !fs::exists(path))
    throw StageNotMade{
        "evaluate",
        static_cast<long>(std::max<size_t>(1, ev.policies.size()) * ev.spec.tuples.size()) *
            ev.spec.trials,
        "episodes", context.jobs};
  auto read = [&] {
    std::ifstream file(path);
    std::stringstream text;
    text << file.rdbuf();
    return result_from_json(text.str(), path.string());
  };
  auto episodes = [&](const ResultData& out) {
    return static_cast<long>(out.runs.size() * ev.spec.tuples.size()) * ev.spec.trials;
  };
  if (context.slurm) {  // the job's worker takes the entry's lock
    const bool cached = run_on_slurm_unless_made(stage, context);
    ResultData out = read();
    cached ? timer.cached() : timer.made(episodes(out), "episodes");
    return out;
  }
  const auto lock = lock_unless_made(
      path, "evaluate", [&] { return made(stage); }, context.interrupt);
  if (!lock) {
    ResultData cached = read();
    timer.cached();
    return cached;
  }
  lock->remove_temporaries(path);
  lock->remove_temporaries_in(ev.spec.video_dir);  // videos a killed run was writing
  ResultData out = run_evaluation(ev, path, context.jobs);
  timer.made(episodes(out), "episodes");
  return out;
}

}  // namespace tess::experiment
