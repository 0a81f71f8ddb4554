// encoder_errors: how well pose encoders locate the entities in a dataset's frames. For each
// encoder file (a pretrained .tenc, or a policy .tpol whose encoder may have trained with it),
// the rms position error (over x, y, z, in mm) of every entity, and of the objects binned by the
// hand's distance from them, on demos i % 10 == 9: the demos pose pretraining held out (a policy
// that trained its encoder saw them, through its flow loss only). Every entity's error is also
// split into its mean over each demo (an offset for the whole episode, evaluate's obs_noise) and
// what varies within the demo about it (obs_jitter); the squares of the two add up to its square.
// Usage: encoder_errors DATASET.hdf5 ENCODER.tenc|POLICY.tpol...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include "tess/data/dataset.hpp"
#include "tess/experiment/demos_facts.hpp"
#include "tess/experiment/tokens.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"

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

void report(const data::Dataset& d, const std::string& file) {
  const auto enc = encoder_of(file);
  const int entities = enc->config().targets / nn::kPoseDim;
  const int objects = static_cast<int>(experiment::demos_facts(d).scene.objects.size());
  constexpr double kEdges[] = {0.03, 0.06, 0.12, 1e9};  // m, as the pretraining's .json bins
  double near[4] = {}, all = 0, offsets = 0;
  long n[4] = {}, cells = 0;
  for (int i = 9; i < d.size(); i += 10) {
    const data::DemoRecord r = d.read(i, true);
    const Eigen::MatrixXf truth =
        experiment::state_tokens(r.object.data(), r.steps, r.object_dim(), entities);
    const Eigen::MatrixXf est =
        enc->encode({r.agentview_image.data(), r.robot0_eye_in_hand_image.data()}, r.steps);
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
        int b = 0;
        while ((at - hand).norm() > kEdges[b]) ++b;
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
  const char* bins[] = {"up to 3 cm", "3-6 cm", "6-12 cm", "farther"};
  for (int b = 0; b < 4; ++b)
    std::printf(" %s %.1f (%ld)%s", bins[b], n[b] ? 1000 * std::sqrt(near[b] / n[b]) : NAN, n[b],
                b < 3 ? "," : "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: encoder_errors DATASET.hdf5 ENCODER.tenc|POLICY.tpol...\n");
    return 2;
  }
  try {
    const data::Dataset d = data::Dataset::open(argv[1]);
    for (int k = 2; k < argc; ++k) report(d, argv[k]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "encoder_errors: %s\n", e.what());
    return 1;
  }
  return 0;
}
