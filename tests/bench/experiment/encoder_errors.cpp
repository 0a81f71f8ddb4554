// encoder_errors: how well pose encoders locate the entities in a dataset's frames. For each
// encoder file (a pretrained .tenc, or a policy .tpol whose encoder may have trained with it),
// the rms position error (over x, y, z, in mm) of every entity, and of the objects binned by the
// hand's distance from them, on demos i % 10 == 9: the demos pose pretraining held out (a policy
// that trained its encoder saw them, through its flow loss only). Every entity's error is also
// split into its mean over each demo (an offset for the whole episode, evaluate's obs_noise) and
// what varies within the demo about it (obs_jitter); the squares of the two add up to its square.
// Then the objects' error along each axis, and how well the keypoints that pretraining
// supervised place the objects in each camera (keypoint_report), and what a readout that trusts
// the eye-in-hand keypoint where it agrees with the regression would give (gated_ray_report).
// Usage: encoder_errors DATASET.hdf5 ENCODER.tenc|POLICY.tpol...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "tess/data/dataset.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/experiment/tokens.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"
#include "tess/sim/camera.hpp"

namespace {

using namespace tess;

std::shared_ptr<const nn::PoseEncoder> encoder_of(const std::string& file) {
  if (file.size() > 5 && file.substr(file.size() - 5) == ".tpol") {
    auto e = nn::load_policy(file).pose_encoder;
    if (!e) throw std::runtime_error(file + ": a policy without a pose encoder");
    return e;
  }
  return std::make_shared<const nn::PoseEncoder>(nn::load_pose_encoder(file));
}

// A held-out demo as one encoder sees it: the recorded state tokens, the encoder's estimates
// and its keypoints, step by step.
struct Seen {
  const data::DemoRecord* r;
  Eigen::MatrixXf truth, est, points;
};

// The demos pose pretraining held out, read once for every encoder.
std::vector<data::DemoRecord> heldout_demos(const data::Dataset& d) {
  std::vector<data::DemoRecord> out;
  for (int i = 9; i < d.size(); i += 10) out.push_back(d.read(i, true));
  return out;
}

std::vector<Seen> encode(const std::vector<data::DemoRecord>& demos, const nn::PoseEncoder& enc) {
  const int entities = enc.config().targets / nn::kPoseDim;
  std::vector<Seen> out;
  for (const data::DemoRecord& r : demos) {
    Seen s{
        &r, experiment::state_tokens(r.object.data(), r.steps, r.object_dim(), entities), {}, {}};
    s.est = enc.encode({r.agentview_image.data(), r.robot0_eye_in_hand_image.data()}, r.steps,
                       &s.points);
    out.push_back(std::move(s));
  }
  return out;
}

// The bins of the hand's distance from an object, as the pretraining's .json has them.
constexpr double kEdges[] = {0.03, 0.06, 0.12, 1e9};  // m
const char* const kBins[] = {"up to 3 cm", "3-6 cm", "6-12 cm", "farther"};

int distance_bin(const Eigen::Vector3d& at, const Eigen::Vector3d& hand) {
  int b = 0;
  while ((at - hand).norm() > kEdges[b]) ++b;
  return b;
}

// The hand's pose at step t of a demo.
sim::Pose hand_pose(const data::DemoRecord& r, int t) {
  sim::Pose eef;
  std::copy_n(r.robot0_eef_pos.begin() + 3 * t, 3, eef.pos.begin());
  std::copy_n(r.robot0_eef_quat.begin() + 4 * t, 4, eef.quat.begin());
  return eef;
}

// The ray from a camera through image position (x, y) in pixels, and where it meets height z.
struct Ray {
  Eigen::Vector3d eye, dir;
  Ray(const sim::CameraView& view, double x, double y, const nn::PoseEncoderConfig& cfg)
      : eye(view.eye[0], view.eye[1], view.eye[2]) {
    const std::array<double, 3> d = sim::pixel_ray(view, x, y, cfg.width, cfg.height);
    dir = Eigen::Vector3d(d[0], d[1], d[2]);
  }
  Eigen::Vector3d at_height(double z) const { return eye + (z - eye.z()) / dir.z() * dir; }
};

void report(const std::vector<Seen>& seen, int entities, int objects, const std::string& file) {
  double near[4] = {}, all = 0, offsets = 0;
  Eigen::Vector3d axes = Eigen::Vector3d::Zero();  // the objects' squared error along x, y, z
  long n[4] = {}, cells = 0;
  for (const Seen& s : seen) {
    const data::DemoRecord& r = *s.r;
    const Eigen::MatrixXf &truth = s.truth, &est = s.est;
    for (int e = 0; e < entities; ++e) {
      const Eigen::MatrixXf miss =
          est.middleRows(e * nn::kPoseDim, 3) - truth.middleRows(e * nn::kPoseDim, 3);
      offsets += static_cast<double>(miss.rowwise().mean().squaredNorm()) / 3 * r.steps;
    }
    for (int t = 0; t < r.steps; ++t) {
      const Eigen::Vector3d hand(r.robot0_eef_pos[3 * t], r.robot0_eef_pos[3 * t + 1],
                                 r.robot0_eef_pos[3 * t + 2]);
      for (int e = 0; e < entities; ++e) {
        const Eigen::Vector3d at = truth.col(t).segment(e * nn::kPoseDim, 3).cast<double>();
        const double sq =
            (est.col(t).segment(e * nn::kPoseDim, 3).cast<double>() - at).squaredNorm() / 3;
        all += sq;
        ++cells;
        if (e >= objects) continue;
        axes += (est.col(t).segment(e * nn::kPoseDim, 3).cast<double>() - at).cwiseAbs2();
        const int b = distance_bin(at, hand);
        near[b] += sq;
        ++n[b];
      }
    }
  }
  const double cells_d = static_cast<double>(cells);
  std::printf(
      "%s\n  every entity %.1f mm (per-demo offset %.1f, within the demo %.1f);\n"
      "  objects by the hand's distance:",
      file.c_str(), 1000 * std::sqrt(all / cells_d), 1000 * std::sqrt(offsets / cells_d),
      1000 * std::sqrt(std::max(0.0, all - offsets) / cells_d));
  for (int b = 0; b < 4; ++b)
    std::printf(" %s %.1f (%ld)%s", kBins[b], n[b] ? 1000 * std::sqrt(near[b] / n[b]) : NAN, n[b],
                b < 3 ? "," : "\n");
  long objects_seen = 0;
  for (int b = 0; b < 4; ++b) objects_seen += n[b];
  const Eigen::Vector3d rms = 1000 * (axes / static_cast<double>(objects_seen)).cwiseSqrt();
  std::printf("  objects along x, y, z: %.1f, %.1f, %.1f\n", rms.x(), rms.y(), rms.z());
}

// How far each object's supervised keypoint (channel e, on the middle map) falls from where the
// object projects, per camera, by the hand's distance from the object: in pixels of the frame,
// and as the sideways distance at the object's depth that it stands for.
void keypoint_report(const std::vector<Seen>& seen, const nn::PoseEncoderConfig& cfg,
                     int scene_objects) {
  const int F = cfg.features, objects = std::min(F, scene_objects);
  double px[2][3] = {}, mm[2][3] = {};  // [camera][held, 3-12 cm, farther], squared
  long n[2][3] = {};
  // The eye-in-hand keypoint's ray met with the plane at the regression's height, against the
  // regression, in x and y, for objects whose regressed position is within 12 cm of the hand;
  // and, as the bound of what the ray can do, at the true height for objects truly that near.
  double ray_sq = 0, regression_sq = 0, bound_sq = 0;
  long rays = 0, bounds = 0;
  for (const Seen& s : seen) {
    const data::DemoRecord& r = *s.r;
    const Eigen::MatrixXf &truth = s.truth, &est = s.est, &points = s.points;
    for (int t = 0; t < r.steps; ++t) {
      const sim::Pose eef = hand_pose(r, t);
      const Eigen::Vector3d hand(eef.pos[0], eef.pos[1], eef.pos[2]);
      for (int c = 0; c < 2; ++c) {
        const sim::CameraView view =
            sim::camera_view(c == 0 ? sim::CameraId::agentview : sim::CameraId::eye_in_hand, eef);
        const Eigen::Vector3d eye(view.eye[0], view.eye[1], view.eye[2]),
            look = (Eigen::Vector3d(view.target[0], view.target[1], view.target[2]) - eye)
                       .normalized();
        for (int e = 0; e < objects; ++e) {
          const Eigen::Vector3d at = truth.col(t).segment(e * nn::kPoseDim, 3).cast<double>();
          const auto [x, y] =
              nn::keypoint_pixel(cfg, points(c * 2 * F + e, t), points(c * 2 * F + F + e, t));
          const Eigen::Vector3d guess = est.col(t).segment(e * nn::kPoseDim, 3).cast<double>();
          if (c == 1) {
            const Ray ray(view, x, y, cfg);
            if ((guess - hand).norm() <= 0.12) {
              ray_sq += (ray.at_height(guess.z()) - at).head<2>().squaredNorm() / 2;
              regression_sq += (guess - at).head<2>().squaredNorm() / 2;
              ++rays;
            }
            if ((at - hand).norm() <= 0.12) {
              bound_sq += (ray.at_height(at.z()) - at).head<2>().squaredNorm() / 2;
              ++bounds;
            }
          }
          const auto proj = sim::project(view, {at.x(), at.y(), at.z()}, cfg.width, cfg.height);
          if (!proj) continue;
          const double err = std::hypot(x - (*proj)[0], y - (*proj)[1]);
          const double metres_per_pixel =
              2 * (at - eye).dot(look) * std::tan(view.fovy_deg * M_PI / 360) / cfg.height;
          const double away = (at - hand).norm();
          const int b = away <= 0.03 ? 0 : (away <= 0.12 ? 1 : 2);
          px[c][b] += err * err;
          mm[c][b] += 1e6 * err * err * metres_per_pixel * metres_per_pixel;
          ++n[c][b];
        }
      }
    }
  }
  const char* cams[] = {"agentview", "eye in hand"};
  const char* bins[] = {"up to 3 cm from the hand", "3-12 cm", "farther"};
  for (int c = 0; c < 2; ++c) {
    std::printf("  %s keypoints of the objects, rms:", cams[c]);
    for (int b = 0; b < 3; ++b)
      std::printf(" %s %.1f px = %.1f mm (%ld)%s", bins[b], std::sqrt(px[c][b] / n[c][b]),
                  std::sqrt(mm[c][b] / n[c][b]), n[c][b], b < 2 ? "," : "\n");
  }
  std::printf(
      "  objects regressed within 12 cm of the hand (%ld), rms over x and y: the eye in "
      "hand keypoint's ray at the regressed height %.1f mm, the regression %.1f mm\n",
      rays, 1000 * std::sqrt(ray_sq / rays), 1000 * std::sqrt(regression_sq / rays));
  std::printf("  objects within 12 cm of the hand (%ld): the ray at the true height %.1f mm\n",
              bounds, 1000 * std::sqrt(bound_sq / bounds));
}

// A readout that trusts the eye-in-hand keypoint where it agrees with the regression: the ray
// through it met with the regressed height replaces the regressed x and y when the two lie within
// `gate` metres of each other. Its rms error over x and y, against the regression's, by the
// hand's true distance from the object.
void gated_ray_report(const std::vector<Seen>& seen, const nn::PoseEncoderConfig& cfg,
                      int scene_objects, double gate) {
  const int F = cfg.features, objects = std::min(F, scene_objects);
  double reg[4] = {}, gated[4] = {};
  long n[4] = {}, used[4] = {};
  for (const Seen& s : seen) {
    const data::DemoRecord& r = *s.r;
    for (int t = 0; t < r.steps; ++t) {
      const sim::Pose eef = hand_pose(r, t);
      const Eigen::Vector3d hand(eef.pos[0], eef.pos[1], eef.pos[2]);
      const sim::CameraView view = sim::camera_view(sim::CameraId::eye_in_hand, eef);
      for (int e = 0; e < objects; ++e) {
        const Eigen::Vector3d at = s.truth.col(t).segment(e * nn::kPoseDim, 3).cast<double>();
        const Eigen::Vector3d guess = s.est.col(t).segment(e * nn::kPoseDim, 3).cast<double>();
        const auto [x, y] = nn::keypoint_pixel(cfg, s.points(2 * F + e, t), s.points(3 * F + e, t));
        const Ray ray(view, x, y, cfg);
        Eigen::Vector3d out = guess;
        bool use = false;
        if (ray.dir.z() < -1e-6) {
          const Eigen::Vector3d p = ray.at_height(guess.z());
          if ((p - guess).head<2>().norm() <= gate) {
            out.head<2>() = p.head<2>();
            use = true;
          }
        }
        const int b = distance_bin(at, hand);
        reg[b] += (guess - at).head<2>().squaredNorm() / 2;
        gated[b] += (out - at).head<2>().squaredNorm() / 2;
        used[b] += use;
        ++n[b];
      }
    }
  }
  std::printf("  gated ray (gate %.0f mm), rms over x and y, regression -> gated (share used):",
              1000 * gate);
  for (int b = 0; b < 4; ++b)
    std::printf(" %s %.1f -> %.1f (%.0f%%)%s", kBins[b], 1000 * std::sqrt(reg[b] / n[b]),
                1000 * std::sqrt(gated[b] / n[b]), 100.0 * used[b] / n[b], b < 3 ? "," : "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: encoder_errors DATASET.hdf5 ENCODER.tenc|POLICY.tpol...\n");
    return 2;
  }
  try {
    const data::Dataset d = data::Dataset::open(argv[1]);
    const int objects = static_cast<int>(experiment::demos_facts(d).scene.objects.size());
    const std::vector<data::DemoRecord> demos = heldout_demos(d);
    for (int k = 2; k < argc; ++k) {
      const auto enc = encoder_of(argv[k]);
      const std::vector<Seen> seen = encode(demos, *enc);
      report(seen, enc->config().targets / nn::kPoseDim, objects, argv[k]);
      keypoint_report(seen, enc->config(), objects);
      for (double gate : {0.02, 0.04, 0.06, 0.1})
        gated_ray_report(seen, enc->config(), objects, gate);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "encoder_errors: %s\n", e.what());
    return 1;
  }
  return 0;
}
