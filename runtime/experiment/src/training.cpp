// The train and finetune stages, and the conversion of datasets into training data.
#include "tess/experiment/training.hpp"

#include <cstdio>
#include <exception>
#include <mutex>

#include "tess/base/fnv1a.hpp"
#include "tess/experiment/cache_lock.hpp"
#include "tess/experiment/pose_pretraining.hpp"
#include "tess/experiment/progress.hpp"
#include "tess/experiment/slurm.hpp"
#include "tess/experiment/stage.hpp"
#include "tess/experiment/tokens.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace tess::experiment {

namespace fs = std::filesystem;

namespace {

// Demo i's instruction levels, from the instruction `demos` recorded for its tuple.
std::vector<int> levels_of(const DemosFacts& facts, const data::DemoRecord& demo,
                           const std::string& path, int i) {
  const std::string key = tuple_key(demo.tuple);
  const std::string where = path + ": data/demo_" + std::to_string(i) + ": ";
  auto it = facts.instructions.find(key);
  if (it == facts.instructions.end() || it->second.size() != facts.vocab.size())
    throw data::DataError(where + "tuple " + key + " has no instruction");
  try {
    return vocabulary_levels(facts.vocab, it->second);
  } catch (const std::invalid_argument& e) {
    throw data::DataError(where + e.what());
  }
}

// One demo in the network's layout (column per step), observations in the policy's mode: rgb
// through the pretrained pose encoder when there is one (with its keypoints when `keypoints`),
// else through the random one.
nn::Demo to_nn_demo(const data::DemoRecord& d, const std::string& obs,
                    const nn::FrozenEncoder* encoder, const nn::PoseEncoder* pose, bool keypoints,
                    int entities) {
  nn::Demo out;
  const int T = d.steps;
  if (pose) {
    out.obs = pose_tokens(*pose, d.agentview_image.data(), d.robot0_eye_in_hand_image.data(), T,
                          keypoints);
  } else if (obs == "rgb") {
    out.obs = rgb_tokens(*encoder, d.agentview_image.data(), d.robot0_eye_in_hand_image.data(), T);
  } else {
    out.obs = state_tokens(d.object.data(), T, d.object_dim(), entities);
  }
  out.proprio = proprio_tokens(d.robot0_eef_pos.data(), d.robot0_eef_quat.data(),
                               d.robot0_gripper_qpos.data(), T);
  out.actions = Eigen::Map<const Eigen::MatrixXf>(d.actions.data(), 7, T);
  return out;
}

// Each step's frames of both cameras side by side, as nn::Demo::frames holds them.
std::vector<std::uint8_t> interleaved_frames(const data::DemoRecord& d) {
  std::vector<std::uint8_t> out;
  out.reserve(d.agentview_image.size() + d.robot0_eye_in_hand_image.size());
  for (int t = 0; t < d.steps; ++t) d.append_frames(t, out);
  return out;
}

// Demo i of `d` converted for training.
nn::Demo converted_demo(const data::Dataset& d, const DemosFacts& facts, int i,
                        const std::string& obs, const nn::FrozenEncoder* encoder,
                        const nn::PoseEncoder* pose, bool keypoints, bool frames,
                        std::mutex& reading) {
  data::DemoRecord demo;
  {
    const std::lock_guard<std::mutex> lock(reading);  // the HDF5 library is not thread-safe
    demo = d.read(i, obs == "rgb");
  }
  if (obs == "rgb" && demo.image_height == 0)
    throw data::DataError(d.path() +
                          ": made with images: false, so obs: \"rgb\" cannot train on it");
  nn::Demo nd = to_nn_demo(demo, obs, encoder, pose, keypoints, facts.entities());
  nd.instruction = levels_of(facts, demo, d.path(), i);
  if (frames) nd.frames = interleaved_frames(demo);
  return nd;
}

// Every demo of `d` converted, on `threads` threads: each encodes with its own copy of the
// encoder (encode() reuses its activations), and a demo's tokens do not depend on which thread
// made them. The first bad demo's error is thrown, as a loop over the demos would.
std::shared_ptr<const TrainingData> convert(const data::Dataset& d, const std::string& obs,
                                            const nn::PoseEncoder* pose, bool keypoints,
                                            bool frames, int threads) {
  auto td = std::make_shared<TrainingData>();
  td->facts = demos_facts(d);
  const int n = d.size(), T = std::max(1, threads);
  std::vector<std::unique_ptr<nn::PoseEncoder>> poses;  // one per thread
  std::vector<std::unique_ptr<nn::FrozenEncoder>> randoms;
  for (int k = 0; k < T; ++k) {
    if (pose)
      poses.push_back(std::make_unique<nn::PoseEncoder>(*pose));
    else if (obs == "rgb")
      randoms.push_back(std::make_unique<nn::FrozenEncoder>(encoder_for(td->facts)));
  }
  td->data.demos.resize(static_cast<std::size_t>(n));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  Progress progress(obs == "rgb" ? "encode frames" : "load demos", n, "demos");
  std::mutex reading, counting;
  long done = 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(T)
  for (int i = 0; i < n; ++i) {
#ifdef _OPENMP
    const auto k = static_cast<std::size_t>(omp_get_thread_num());
#else
    const std::size_t k = 0;
#endif
    try {
      td->data.demos[static_cast<std::size_t>(i)] =
          converted_demo(d, td->facts, i, obs, randoms.empty() ? nullptr : randoms[k].get(),
                         poses.empty() ? nullptr : poses[k].get(), keypoints, frames, reading);
    } catch (...) {
      errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(counting);
    progress.update(++done);
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  progress.finish();
  return td;
}

// Training progress on the terminal: steps done, rate, time left and the running loss.
void show_progress(nn::TrainOptions& o, Progress& progress) {
  o.progress_every = std::max(1, std::min(50, o.steps / 100));
  o.progress = [&progress](const nn::TrainProgress& p) {
    char loss[32];
    std::snprintf(loss, sizeof loss, "loss %.4f", p.loss);
    progress.update(p.step, loss);
  };
}

// The policy trained (or finetuned) with `opts` on the stage's data.
TrainedPolicy train_once(const Training& t, const nn::TrainOptions& opts,
                         TrainingDataCache* converted) {
  std::shared_ptr<const data::Dataset> data = t.loaded_data;
  if (!data) data = std::make_shared<const data::Dataset>(data::Dataset::open(t.data));
  TrainingDataCache local;
  TrainingDataCache& cache = converted ? *converted : local;
  TrainedPolicy out;
  if (t.finetune) {
    std::shared_ptr<const TrainedPolicy> base = t.loaded_base;
    if (!base) base = std::make_shared<const TrainedPolicy>(load_trained_policy(t.base));
    auto td = cache.get(*data, *base, opts.encoder_lr > 0, opts.threads);
    const nn::Policy& src = *base->policy;
    auto copy = std::make_shared<nn::Policy>(src.config);
    copy->model->params().value = src.model->params().value;
    copy->norm = src.norm;
    copy->optimizer = src.optimizer;
    copy->ema = src.ema;
    copy->losses = src.losses;
    copy->encoder = src.encoder;
    copy->pose_encoder = src.pose_encoder;
    nn::finetune(*copy, td->data, opts);
    out.policy = copy;
    out.obs = base->obs;
    out.vocab = base->vocab;
    return out;
  }
  std::shared_ptr<const nn::PoseEncoder> pose = t.loaded_encoder;
  if (!pose && !t.pose_encoder.empty())
    pose = std::make_shared<const nn::PoseEncoder>(nn::load_pose_encoder(t.pose_encoder));
  auto td = t.true_poses ? cache.get(*data, "state", nullptr, false, false, opts.threads)
                         : cache.get(*data, t.obs, pose.get(), nn::reads_keypoints(t.config),
                                     opts.encoder_lr > 0, opts.threads);
  std::unique_ptr<const SupervisionFrames> supervision;
  if (opts.encoder_lr > 0 && pose && t.supervision_weight > 0)
    supervision =
        supervision_frames(*data, pose->config(), t.supervision_layouts, t.supervision_grasps,
                           static_cast<float>(t.supervision_weight));
  auto trained = std::make_shared<nn::Policy>(nn::train_policy(
      td->data, t.config, opts, pose, supervision ? &supervision->supervision : nullptr));
  if (t.obs == "rgb" && !pose) trained->encoder = encoder_for(td->facts);
  out.policy = trained;
  out.obs = t.obs;
  out.vocab = td->facts.vocab;
  return out;
}

}  // namespace

std::shared_ptr<const TrainingData> TrainingDataCache::get(const data::Dataset& d,
                                                           const std::string& obs,
                                                           const nn::PoseEncoder* pose,
                                                           bool keypoints, bool frames,
                                                           int threads) {
  std::string key = d.info().key + "/" + obs;
  if (pose) {
    key += "/pose-" + weights_key(*pose);  // one loaded again from the cache converts nothing twice
    if (keypoints) key += "/keypoints";
    if (frames) key += "/frames";
  }
  keypoints = keypoints && pose;
  frames = frames && pose;
  if (auto it = converted_.find(key); it != converted_.end()) return it->second;
  auto td = convert(d, obs, pose, keypoints, frames, threads);
  converted_[key] = td;
  return td;
}

std::shared_ptr<const TrainingData> TrainingDataCache::get(const data::Dataset& d,
                                                           const TrainedPolicy& p, bool frames,
                                                           int threads) {
  auto td = get(d, p.obs, p.policy->pose_encoder.get(), nn::reads_keypoints(p.policy->config),
                frames, threads);
  if (td->facts.vocab != p.vocab)
    throw std::runtime_error("the dataset's instruction levels differ from the policy's");
  return td;
}

std::string weights_key(const nn::PoseEncoder& e) {
  base::Fnv1a h;
  h.add(e.params().value.data(), sizeof(float) * static_cast<std::size_t>(e.params().value.size()));
  return h.hex();
}

nn::EncoderConfig encoder_for(const DemosFacts& f) {
  nn::EncoderConfig cfg;
  cfg.height = f.scene.camera.height;
  cfg.width = f.scene.camera.width;
  cfg.patch = cfg.height % 14 == 0 ? 14 : (cfg.height % 8 == 0 ? 8 : cfg.height);
  return cfg;
}

const char* timed_kind(bool finetune, const std::string& obs, double encoder_lr) {
  if (finetune) return "finetune";
  if (obs != "rgb") return "train";
  return encoder_lr > 0 ? "train_e2e" : "train_rgb";
}

TrainedPolicy run_training(const Training& t, const std::string& key, const fs::path& output,
                           TrainingDataCache* converted) {
  const std::string kind = t.finetune ? "finetune" : "policy";
  const std::string stage = t.finetune ? "finetune" : "train";  // what the progress line calls it
  const std::string partial = output.string() + ".partial";
  nn::TrainOptions opts = t.options;
  Progress progress(stage, opts.steps, "steps");
  show_progress(opts, progress);
  opts.checkpoint_path = partial;
  opts.resumed = [&](int step) {
    progress.resume_at(step);
    std::fprintf(stderr,
                 "%s %s-%s: resuming from step %d of %d (an interrupted run's checkpoint)\n",
                 stage.c_str(), kind.c_str(), key.c_str(), step, opts.steps);
  };
  TrainedPolicy p;
  try {
    p = train_once(t, opts, converted);
  } catch (const nn::CheckpointError& e) {
    if (std::string(e.what()).rfind("checkpoint '" + partial + "'", 0) != 0) throw;
    std::fprintf(stderr, "warning: %s; training starts again from step 0\n", e.what());
    fs::remove(partial);
    p = train_once(t, opts, converted);
  }
  p.key = key;
  p.path = output.string();
  save_trained_policy(p, output.string());
  std::error_code ec;
  fs::remove(partial, ec);  // a leftover only costs disk: the finished policy is what a rerun finds
  return p;
}

TrainedPolicy trained_policy(const StageContext& context, Training t,
                             TrainingDataCache* converted) {
  const Stage stage = make_stage(std::move(t), context);
  const Training& tr = std::get<Training>(stage.inputs);
  const fs::path& path = stage.output;
  const std::string name = stage.kind();
  const std::string timed = timed_kind(tr.finetune, tr.obs, tr.options.encoder_lr);
  const StageTimer timer(context, timed, path, tr.options.threads);
  if (context.dry_run && !made(stage))
    throw StageNotMade{timed, tr.options.steps, "steps", tr.options.threads};
  if (context.slurm) {  // the job's worker takes the entry's lock
    const bool cached = run_on_slurm_unless_made(stage, context);
    TrainedPolicy p = load_trained_policy(path.string());
    cached ? timer.cached() : timer.made(tr.options.steps, "steps");
    return p;
  }
  const auto lock = lock_unless_made(
      path, name, [&] { return made(stage); }, context.interrupt);
  if (!lock) {
    TrainedPolicy cached = load_trained_policy(path.string());
    timer.cached();
    return cached;
  }
  for (const std::string& file :
       {path.string(), path.string() + ".json", path.string() + ".partial"})
    lock->remove_temporaries(file);
  TrainedPolicy p = run_training(tr, stage.key, path, converted);
  timer.made(tr.options.steps, "steps");
  return p;
}

}  // namespace tess::experiment
