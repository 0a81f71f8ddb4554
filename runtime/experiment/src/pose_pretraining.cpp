// The pose encoder's pretraining data: a sample of a dataset's frames (both cameras) with their
// state tokens, every tenth demo held out to measure how well the encoder locates each entity,
// and frames of new layouts of the dataset's scene with the hand wandering over the table, and
// optionally with the scripted oracle grasping an object and carrying it. The demos hold a few
// hundred layouts at most: on those alone the encoder learns them by heart and does not locate
// objects in a layout it has not seen. Every frame is also labelled with where
// each entity is in both cameras (the renderer's projection of its recorded position), which
// trains one keypoint channel per entity directly.
#include "tess/experiment/pose_pretraining.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tess/design/output.hpp"
#include "tess/experiment/cache_lock.hpp"
#include "tess/experiment/progress.hpp"
#include "tess/experiment/slurm.hpp"
#include "tess/experiment/stage.hpp"
#include "tess/experiment/tokens.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"
#include "tess/sim/camera.hpp"
#include "tess/sim/observation.hpp"
#include "tess/sim/oracle.hpp"
#include "tess/sim/renderer.hpp"
#include "tess/sim/rng.hpp"
#include "tess/sim/world.hpp"

namespace tess::experiment {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr long kMaxFrames = 20000;  // about 850 MB of 84 x 84 frames from both cameras
constexpr int kHeldOutEvery = 10;   // demo i is held out when i % 10 == 9

struct Frames {
  std::vector<std::uint8_t> pixels;  // frame-major, then camera, then H x W x 3
  Eigen::MatrixXf targets;           // (entities * 7, frames)
  std::vector<char> heldout;
  nn::KeypointSupervision keypoints;  // where each entity is in both cameras' frames
  std::vector<double> hands;          // the hand's position, 3 a frame
};

// Where each entity of state tokens `tokens` is in both cameras' frames with the hand at `eef`.
void add_keypoints(const nn::PoseEncoderConfig& cfg, const Eigen::VectorXf& tokens,
                   const sim::Pose& eef, Frames& f) {
  for (sim::CameraId id : {sim::CameraId::agentview, sim::CameraId::eye_in_hand}) {
    const sim::CameraView view = sim::camera_view(id, eef);
    for (int e = 0; e < f.keypoints.channels; ++e) {
      const float* p = tokens.data() + static_cast<std::ptrdiff_t>(e) * nn::kPoseDim;
      const auto at = sim::project(view, {p[0], p[1], p[2]}, cfg.width, cfg.height);
      f.keypoints.targets.push_back(at ? nn::keypoint_target(cfg, (*at)[0], (*at)[1])
                                       : nn::KeypointTarget{});
    }
  }
}

// Records the frame of both cameras at observation `o` (state tokens, keypoints, hand).
void add_frame(const nn::PoseEncoderConfig& cfg, const sim::Observation& o, int entities, Frames& f,
               std::vector<Eigen::VectorXf>& targets) {
  for (const sim::Image* img : {&o.agentview_image, &o.robot0_eye_in_hand_image})
    f.pixels.insert(f.pixels.end(), img->data.begin(), img->data.end());
  targets.push_back(
      state_tokens(o.object.data(), 1, static_cast<int>(o.object.size()), entities).col(0));
  add_keypoints(cfg, targets.back(), {o.robot0_eef_pos, o.robot0_eef_quat}, f);
  f.hands.insert(f.hands.end(), o.robot0_eef_pos.begin(), o.robot0_eef_pos.end());
  f.heldout.push_back(0);
}

// `layouts` new layouts, each seen at the start pose and after three moves of the hand (gripper
// open or closed at random), each towards a random point over the table or, half the time, just
// above a random object, receptacle or button, as a policy's hand comes to them: four frames a
// layout.
void add_layout_frames(const nn::PoseEncoderConfig& cfg, const sim::SceneSpec& spec, int layouts,
                       int entities, Frames& f, std::vector<Eigen::VectorXf>& targets) {
  sim::Renderer renderer(spec.camera.width, spec.camera.height);
  Progress progress("encoder layouts", layouts, "layouts");
  for (int i = 0; i < layouts; ++i) {
    const std::uint64_t s = derive_seed(cfg.seed, {static_cast<std::uint64_t>(i)});
    sim::World world(spec, s);
    sim::Rng rng(s ^ 0x6c61796fu);
    for (int move = 0; move < 4; ++move) {
      if (move > 0) {
        const double h = 0.8 * spec.table_half;
        std::array<double, 3> goal{rng.uniform(-h, h), rng.uniform(-h, h), rng.uniform(0.02, 0.3)};
        if (rng.uniform(0, 1) < 0.5) {
          const int n =
              static_cast<int>(spec.objects.size() + spec.receptacles.size() + spec.buttons.size());
          const int e = std::min(n - 1, static_cast<int>(rng.uniform(0, n)));
          const int o = static_cast<int>(spec.objects.size()),
                    r = static_cast<int>(spec.receptacles.size());
          const sim::Pose at = e < o       ? world.object(e)
                               : e < o + r ? world.receptacle(e - o)
                                           : world.button(e - o - r);
          goal = {at.pos[0] + rng.uniform(-0.03, 0.03), at.pos[1] + rng.uniform(-0.03, 0.03),
                  at.pos[2] + rng.uniform(0.03, 0.2)};
        }
        const double grip = rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0;
        const int steps = 5 + static_cast<int>(rng.uniform(0, 20));
        for (int t = 0; t < steps; ++t) {
          const sim::Pose eef = world.eef();
          sim::Action a{};
          for (int k = 0; k < 3; ++k)
            a[static_cast<size_t>(k)] = std::clamp(
                10.0 * (goal[static_cast<size_t>(k)] - eef.pos[static_cast<size_t>(k)]), -1.0, 1.0);
          a[6] = grip;
          world.step(a);
        }
      }
      add_frame(cfg, sim::observe(world, &renderer), entities, f, targets);
    }
    progress.update(i + 1);
  }
  progress.finish();
}

// `grasps` new layouts in which the oracle picks a random object and carries it towards a random
// receptacle. Of the steps where the hand is within kNearHand of that object (coming down to it,
// closing on it, holding it), about kGraspFrames a grasp are rendered, at random: the frames a
// policy grasps from, which the other layouts' hand, stopping 3-20 cm above things, never shows.
void add_grasp_frames(const nn::PoseEncoderConfig& cfg, const sim::SceneSpec& spec, int grasps,
                      int entities, Frames& f, std::vector<Eigen::VectorXf>& targets) {
  constexpr int kGraspFrames = 4;  // frames a grasp, on average
  constexpr int kNearSteps = 60;   // about how many steps of a grasp are that near
  constexpr int kMaxSteps = 160;   // the pick and most of the carry
  if (spec.objects.empty() || spec.receptacles.empty()) return;
  sim::Renderer renderer(spec.camera.width, spec.camera.height);
  Progress progress("encoder grasps", grasps, "grasps");
  for (int i = 0; i < grasps; ++i) {
    const std::uint64_t s =
        derive_seed(cfg.seed ^ 0x6772617370ull, {static_cast<std::uint64_t>(i)});
    sim::World world(spec, s);
    sim::Rng rng(s ^ 0x6c61796fu);
    const auto pick_one = [&](std::size_t n) {
      return std::min(n - 1, static_cast<std::size_t>(rng.uniform(0, static_cast<double>(n))));
    };
    const std::size_t object = pick_one(spec.objects.size());
    const std::string& name = spec.objects[object].name;
    sim::Oracle oracle(
        spec, {sim::pick(name),
               sim::place(name, spec.receptacles[pick_one(spec.receptacles.size())].name)});
    for (int t = 0; t < kMaxSteps && !oracle.finished(); ++t) {
      const sim::Observation o = sim::observe(world, nullptr);
      const sim::Pose at = world.object(static_cast<int>(object));
      double d2 = 0;
      for (int k = 0; k < 3; ++k)
        d2 +=
            std::pow(at.pos[static_cast<size_t>(k)] - o.robot0_eef_pos[static_cast<size_t>(k)], 2);
      if (d2 < kNearHand * kNearHand &&
          rng.uniform(0, 1) < static_cast<double>(kGraspFrames) / kNearSteps)
        add_frame(cfg, sim::observe(world, &renderer), entities, f, targets);
      world.step(oracle.act(o));
    }
    progress.update(i + 1);
  }
  progress.finish();
}

Frames sample_frames(const data::Dataset& d, const sim::SceneSpec& scene, int entities,
                     const nn::PoseEncoderConfig& cfg, int layouts, int grasps) {
  const long stride = std::max(1L, (d.total_steps() + kMaxFrames - 1) / kMaxFrames);
  Frames f;
  f.keypoints.channels = std::min(entities, cfg.features);
  std::vector<Eigen::VectorXf> targets;
  Progress progress("encoder frames", d.size(), "demos");
  for (int i = 0; i < d.size(); ++i) {
    const data::DemoRecord r = d.read(i, true);
    if (r.image_height == 0)
      throw data::DataError(d.path() +
                            ": made with images: false, so obs: \"rgb\" cannot train on it");
    const Eigen::MatrixXf tokens = state_tokens(r.object.data(), r.steps, r.object_dim(), entities);
    for (int t = static_cast<int>(i % stride); t < r.steps; t += static_cast<int>(stride)) {
      r.append_frames(t, f.pixels);
      targets.push_back(tokens.col(t));
      sim::Pose eef;
      std::copy_n(r.robot0_eef_pos.begin() + 3 * t, 3, eef.pos.begin());
      std::copy_n(r.robot0_eef_quat.begin() + 4 * t, 4, eef.quat.begin());
      add_keypoints(cfg, targets.back(), eef, f);
      f.hands.insert(f.hands.end(), eef.pos.begin(), eef.pos.end());
      f.heldout.push_back(i % kHeldOutEvery == kHeldOutEvery - 1);
    }
    progress.update(i + 1);
  }
  progress.finish();
  if (layouts > 0) add_layout_frames(cfg, scene, layouts, entities, f, targets);
  if (grasps > 0) add_grasp_frames(cfg, scene, grasps, entities, f, targets);
  f.targets.resize(static_cast<Eigen::Index>(entities) * nn::kPoseDim,
                   static_cast<Eigen::Index>(targets.size()));
  for (std::size_t j = 0; j < targets.size(); ++j)
    f.targets.col(static_cast<Eigen::Index>(j)) = targets[j];
  return f;
}

// Held-out rms error of each entity's position, in millimetres, and their mean.
json position_errors(const Eigen::VectorXf& rms, int entities) {
  json out = json::array();
  double sum = 0;
  for (int e = 0; e < entities; ++e) {
    const double mm = 1000.0 * rms.segment(e * nn::kPoseDim, 3).norm() / std::sqrt(3.0);
    out.push_back(std::round(mm * 10) / 10);
    sum += mm;
  }
  return {{"per_entity_position_rms_mm", out},
          {"mean_position_rms_mm", std::round(sum / entities * 10) / 10}};
}

// The distance from the hand to object `o` in frame `j`.
double hand_distance(const Frames& f, std::size_t j, int o) {
  const Eigen::Vector3d hand(f.hands[3 * j], f.hands[3 * j + 1], f.hands[3 * j + 2]);
  return (f.targets.col(static_cast<Eigen::Index>(j)).segment(o * nn::kPoseDim, 3).cast<double>() -
          hand)
      .norm();
}

// Whether each frame has an object within kNearHand of the hand.
std::vector<char> near_hand(const Frames& f, int objects) {
  std::vector<char> near(f.heldout.size(), 0);
  for (std::size_t j = 0; j < near.size(); ++j)
    for (int o = 0; o < objects && !near[j]; ++o) near[j] = hand_distance(f, j, o) < kNearHand;
  return near;
}

// The held-out objects' position error (rms over x, y, z, mm) by the hand's distance from them:
// a policy grasps where the hand is close, so that is where the encoder must be accurate.
json errors_by_hand_distance(const nn::PoseEncoder& enc, const std::vector<nn::CameraFrame>& frames,
                             const Frames& f, int objects) {
  constexpr double kEdges[] = {0.03, 0.06, 0.12, 1e9};  // m
  double sq[4] = {};
  long n[4] = {};
  for (std::size_t j = 0; j < frames.size(); ++j) {
    if (!f.heldout[j]) continue;
    const Eigen::VectorXf est = enc.encode(frames[j], 1).col(0);
    for (int o = 0; o < objects; ++o) {
      const Eigen::Vector3d truth =
          f.targets.col(static_cast<Eigen::Index>(j)).segment(o * nn::kPoseDim, 3).cast<double>();
      const double d = hand_distance(f, j, o);
      int b = 0;
      while (d > kEdges[b]) ++b;
      sq[b] += (est.segment(o * nn::kPoseDim, 3).cast<double>() - truth).squaredNorm() / 3;
      ++n[b];
    }
  }
  json out = json::array();
  for (int b = 0; b < 4; ++b)
    out.push_back({{"hand_distance_up_to_m", b < 3 ? json(kEdges[b]) : json(nullptr)},
                   {"object_frames", n[b]},
                   {"rms_mm", n[b] ? json(std::round(10000.0 * std::sqrt(sq[b] / n[b])) / 10)
                                   : json(nullptr)}});
  return out;
}

nn::PoseEncoderConfig encoder_config(const PosePretraining& p) {
  nn::PoseEncoderConfig cfg;
  cfg.height = p.height;
  cfg.width = p.width;
  cfg.targets = p.entities * nn::kPoseDim;
  cfg.steps = p.steps;
  cfg.channels = p.channels;
  cfg.features = p.features;
  cfg.hidden = p.hidden;
  return cfg;
}

// Pretrains on `d` and writes the encoder to `output`, its held-out errors to `output`.json.
std::shared_ptr<nn::PoseEncoder> pretrain(const PosePretraining& p, const data::Dataset& d,
                                          const fs::path& output) {
  const nn::PoseEncoderConfig cfg = encoder_config(p);
  const sim::SceneSpec scene = demos_facts(d).scene;
  const Frames f = sample_frames(d, scene, p.entities, cfg, p.layouts, p.grasps);
  const std::size_t frame = static_cast<std::size_t>(cfg.height) * cfg.width * 3;
  std::vector<nn::CameraFrame> frames;
  for (std::size_t j = 0; j < f.heldout.size(); ++j)
    frames.push_back({f.pixels.data() + 2 * j * frame, f.pixels.data() + (2 * j + 1) * frame});
  const int objects = static_cast<int>(scene.objects.size());
  const std::vector<char> near = near_hand(f, objects);
  // Unweighted, no weights at all: the draws every encoder before the option was made with.
  std::vector<double> weights;
  if (p.near_weight != 1)
    for (char n : near) weights.push_back(n ? p.near_weight : 1.0);
  auto enc = std::make_shared<nn::PoseEncoder>(cfg);
  Progress progress("pretrain encoder", p.steps, "steps");
  const nn::PoseFit fit = nn::train_pose_encoder(
      *enc, frames, f.targets, f.heldout,
      [&](int s) {
        if (s % 20 == 0 || s == p.steps) progress.update(s);
      },
      &f.keypoints, weights);
  progress.finish();
  json info = position_errors(fit.heldout_rms, p.entities);
  info["frames"] = frames.size();
  info["near_hand_frames"] = std::count(near.begin(), near.end(), 1);
  info["near_hand_weight"] = p.near_weight;
  info["final_loss"] = fit.losses.back();
  info["final_keypoint_loss"] = fit.keypoint_losses.back();
  info["object_errors_by_hand_distance"] = errors_by_hand_distance(*enc, frames, f, objects);
  design::write_text_file(output.string() + ".json", info.dump(1) + "\n");
  nn::save_pose_encoder(*enc, output.string());  // last: its presence says the entry is finished
  return enc;
}

}  // namespace

std::unique_ptr<const SupervisionFrames> supervision_frames(const data::Dataset& d,
                                                            const nn::PoseEncoderConfig& cfg,
                                                            int layouts, int grasps, float weight) {
  Frames f =
      sample_frames(d, demos_facts(d).scene, cfg.targets / nn::kPoseDim, cfg, layouts, grasps);
  auto out = std::make_unique<SupervisionFrames>();
  out->pixels = std::move(f.pixels);
  const std::size_t frame = static_cast<std::size_t>(cfg.height) * cfg.width * 3;
  std::vector<Eigen::Index> kept;
  for (std::size_t j = 0; j < f.heldout.size(); ++j)
    if (!f.heldout[j]) {
      const std::uint8_t* at = out->pixels.data() + 2 * j * frame;
      out->supervision.frames.push_back({at, at + frame});
      kept.push_back(static_cast<Eigen::Index>(j));
    }
  out->supervision.targets = f.targets(Eigen::all, kept);
  out->supervision.weight = weight;
  return out;
}

std::string describe(const PosePretraining& p) {
  const nn::PoseEncoderConfig cfg = encoder_config(p);
  // "version": bumped when the network, its loss or the choice of pretraining frames change.
  json j{{"pose_encoder", p.data_key},
         {"version", 4},
         {"steps", p.steps},
         {"layouts", p.layouts},
         {"channels", cfg.channels},
         {"features", cfg.features},
         {"hidden", cfg.hidden},
         {"batch", cfg.batch},
         {"lr", cfg.lr},
         {"seed", cfg.seed}};
  if (p.grasps > 0) j["grasps"] = p.grasps;  // the keys of encoders without them stay
  if (p.near_weight != 1) j["near_weight"] = p.near_weight;
  return j.dump();
}

void run_pose_pretraining(const PosePretraining& p, const fs::path& output) {
  pretrain(p, data::Dataset::open(p.data), output);
}

PretrainedEncoder pretrained_pose_encoder(const StageContext& context, const PosePretraining& p,
                                          const data::Dataset* loaded) {
  const Stage stage = make_stage(p, context);
  const fs::path& path = stage.output;
  const StageTimer timer(context, "pretrain", path);
  if (context.dry_run && !made(stage))
    throw StageNotMade{"pretrain", p.steps, "steps", context.jobs, path.string()};
  auto load = [&] {
    auto cached = std::make_shared<const nn::PoseEncoder>(nn::load_pose_encoder(path.string()));
    if (!(cached->config() == encoder_config(p)))
      throw nn::CheckpointError("checkpoint '" + path.string() + "': a different pose encoder");
    return PretrainedEncoder{cached, path.string()};
  };
  if (context.slurm) {  // the job's worker takes the entry's lock
    StageContext job = context;
    job.slurm_submitted = nullptr;  // what the call promises is its training, not this
    const bool cached = run_on_slurm_unless_made(stage, job);
    const PretrainedEncoder e = load();
    cached ? timer.cached() : timer.made(p.steps, "steps");
    return e;
  }
  const auto lock = lock_unless_made(
      path, "pretrain", [&] { return made(stage); }, context.interrupt);
  if (!lock) {
    const PretrainedEncoder e = load();
    timer.cached();
    return e;
  }
  for (const std::string& file : {path.string(), path.string() + ".json"})
    lock->remove_temporaries(file);
  std::shared_ptr<nn::PoseEncoder> enc =
      loaded ? pretrain(p, *loaded, path) : pretrain(p, data::Dataset::open(p.data), path);
  timer.made(p.steps, "steps");
  return {enc, path.string()};
}

}  // namespace tess::experiment
