// The demos pipeline: one stage per shard of demos, planned in worker processes, then merged;
// shards of an interrupted run are found and kept.
#include "tess/experiment/demos.hpp"

#include <nlohmann/json.hpp>

#include "tess/experiment/cache_lock.hpp"
#include "tess/experiment/progress.hpp"
#include "tess/experiment/slurm.hpp"
#include "tess/experiment/stage.hpp"
#include "tess/experiment/workers.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::experiment {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

data::DemoRecord record_of(const DemoShard& r, const DemoJob& job,
                           const planner::PlannedDemo& demo) {
  const planner::Recording& rec = demo.recording;
  data::DemoRecord d;
  d.task = r.task;
  d.factors = r.factors;
  d.tuple = job.tuple;
  d.seed = demo.seed;
  d.attempts = demo.attempts;
  d.steps = static_cast<int>(rec.actions.size());
  for (int t = 0; t < d.steps; ++t) {
    const sim::Observation& o = rec.observations[t];
    for (double x : rec.actions[t]) d.actions.push_back(static_cast<float>(x));
    d.rewards.push_back(t == d.steps - 1 && rec.outcome.success ? 1.0 : 0.0);
    d.dones.push_back(t == d.steps - 1 ? 1 : 0);
    d.states.insert(d.states.end(), rec.states[t].begin(), rec.states[t].end());
    d.robot0_eef_pos.insert(d.robot0_eef_pos.end(), o.robot0_eef_pos.begin(),
                            o.robot0_eef_pos.end());
    d.robot0_eef_quat.insert(d.robot0_eef_quat.end(), o.robot0_eef_quat.begin(),
                             o.robot0_eef_quat.end());
    d.robot0_gripper_qpos.insert(d.robot0_gripper_qpos.end(), o.robot0_gripper_qpos.begin(),
                                 o.robot0_gripper_qpos.end());
    d.object.insert(d.object.end(), o.object.begin(), o.object.end());
    if (!o.agentview_image.empty()) {
      d.image_height = o.agentview_image.height;
      d.image_width = o.agentview_image.width;
      d.agentview_image.insert(d.agentview_image.end(), o.agentview_image.data.begin(),
                               o.agentview_image.data.end());
      d.robot0_eye_in_hand_image.insert(d.robot0_eye_in_hand_image.end(),
                                        o.robot0_eye_in_hand_image.data.begin(),
                                        o.robot0_eye_in_hand_image.data.end());
    }
  }
  return d;
}

// Shard s of the dataset at `parts`: demos [s * kShardDemos, ...) of the request.
Stage shard_stage(const DemosRequest& r, const data::DatasetInfo& info, int s,
                  const fs::path& parts) {
  DemoShard shard;
  shard.task = r.facts.task;
  shard.factors = r.factors;
  shard.scene = r.facts.scene;
  shard.settings = r.facts.planner;
  shard.episode = r.facts.episode;
  const int n = static_cast<int>(r.jobs.size());
  shard.jobs.assign(r.jobs.begin() + s * kShardDemos,
                    r.jobs.begin() + std::min(n, (s + 1) * kShardDemos));
  shard.info = info;
  return make_stage(std::move(shard), parts / ("shard-" + std::to_string(s) + ".hdf5"));
}

}  // namespace

std::string describe(const DemosRequest& r) {
  json j = env_args(r.facts);
  json jobs = json::array();
  for (const DemoJob& job : r.jobs) {
    json stages = json::array();
    for (const sim::Stage& s : job.stages) stages.push_back(sim::describe(s));
    jobs.push_back({job.tuple, job.instruction, job.seed, stages});
  }
  j["jobs"] = jobs;
  j["factors"] = r.factors;
  return j.dump();
}

void run_demo_shard(const DemoShard& r, const fs::path& output) {
  std::unique_ptr<sim::Renderer> renderer;
  if (r.episode.render)
    renderer = std::make_unique<sim::Renderer>(r.scene.camera.width, r.scene.camera.height);
  data::DatasetWriter writer(output.string(), r.info);
  for (const DemoJob& job : r.jobs) {
    planner::PlannedDemo demo =
        planner::plan_demo(r.scene, job.stages, job.seed, r.settings, r.episode, renderer.get());
    writer.add(record_of(r, job, demo));
  }
  writer.finish();
}

void run_demo_merge(const DemoMerge& m, const fs::path& output) {
  data::DatasetInfo info = m.info;
  info.attempts = 0;  // merge sums the shards' own counts
  data::merge(m.shards, output.string(), info);
}

namespace {

// The request's shard stages, and those not on disk complete (`missing`).
std::vector<Stage> shard_stages(const DemosRequest& r, const data::DatasetInfo& info,
                                const fs::path& parts, std::vector<int>& missing, int& already) {
  const int n = static_cast<int>(r.jobs.size());
  const int shards = (n + kShardDemos - 1) / kShardDemos;
  std::vector<Stage> stages;
  for (int s = 0; s < shards; ++s) {
    stages.push_back(shard_stage(r, info, s, parts));
    const int size = static_cast<int>(std::get<DemoShard>(stages.back().inputs).jobs.size());
    bool usable = false;
    if (fs::exists(stages.back().output)) {
      try {
        usable = data::Dataset::open(stages.back().output.string()).size() == size;
      } catch (const data::DataError&) {
      }
    }
    if (usable)
      already += size;
    else
      missing.push_back(s);
  }
  return stages;
}

}  // namespace

fs::path make_demos(const StageContext& context, const DemosRequest& r) {
  const std::string key = cache_key(describe(r));
  const std::string& task = r.facts.task;
  const fs::path path = context.cache_dir() / ("demos-" + task + "-" + key + ".hdf5");
  const fs::path parts = context.cache_dir() / ("demos-" + task + "-" + key + ".parts");
  const StageTimer timer(context, "demos", path);
  if (context.dry_run && !fs::exists(path))
    throw StageNotMade{"demos", static_cast<long>(r.jobs.size()), "demos", context.jobs};
  // Another run making the same file is waited for; then its file is used. On a cluster each
  // job takes the lock of its own output (the merge job the dataset's).
  std::unique_ptr<CacheLock> lock;
  if (!context.slurm) {
    lock = lock_unless_made(
        path, "demos", [&] { return fs::exists(path); }, context.interrupt);
    if (!lock) {
      timer.cached();
      return path;
    }
    lock->remove_temporaries(path);  // left by a run killed while merging
  } else if (fs::exists(path)) {
    fs::remove_all(parts);  // of a run that stopped after the merge job
    timer.cached();
    return path;
  }

  const data::DatasetInfo info = dataset_info(r.facts, key);
  // Shards already on disk from an interrupted run are complete (written atomically): keep them.
  fs::create_directories(parts);
  if (lock) lock->remove_temporaries_in(parts);  // of a killed worker
  const int n = static_cast<int>(r.jobs.size());
  std::vector<int> missing;
  int already = 0;
  const std::vector<Stage> stages = shard_stages(r, info, parts, missing, already);
  DemoMerge merge{{}, info};
  for (const Stage& s : stages) merge.shards.push_back(s.output.string());
  const Stage merged = make_stage(std::move(merge), path);

  Progress progress("demos " + task, n, "demos");
  if (already > 0)
    std::fprintf(stderr, "demos %s: %d of %d demos found from an interrupted run\n", task.c_str(),
                 already, n);
  progress.update(already);
  StageContext inner = context;
  inner.jobs = 1;  // each shard runs in one worker
  auto shown = [&](int done) { progress.update(std::min(n, already + done * kShardDemos)); };
  if (context.slurm) {
    std::vector<const Stage*> todo;
    for (int s : missing) todo.push_back(&stages[s]);
    run_on_slurm(*context.slurm, {todo, {&merged}}, context, shown);
  } else {
    parallel_map(
        context.jobs, static_cast<int>(missing.size()),
        [&](int item) {
          run(stages[missing[item]], inner);
          return std::string();
        },
        shown);
    run(merged, context);
  }
  fs::remove_all(parts);
  progress.finish();
  timer.made(n - already, "demos");
  return path;
}

}  // namespace tess::experiment
