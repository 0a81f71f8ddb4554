// Writes a network's weights, one batch, tessera's loss and every gradient (double precision)
// to a directory, for torch_reference.py to recompute in PyTorch and compare tensor by tensor;
// the same for the pose encoder in <dir>/pose.
// Usage: policy_export_ref <dir>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "tess/nn/pose_encoder.hpp"
#include "test_util.hpp"

namespace {

using tess::nn::Rng;

void write_bin(const std::filesystem::path& p, const double* data, size_t n) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n * sizeof(double)));
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

// The pose encoder on random frames of two cameras: weights, frames, the output and the gradients
// of sum(output .* R).
void export_pose_encoder(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  tess::nn::PoseEncoderConfig cfg;
  cfg.height = 7, cfg.width = 6, cfg.channels = 3, cfg.features = 4, cfg.hidden = 5,
  cfg.targets = 3;
  tess::nn::Params<double> p;
  tess::nn::PoseNet<double> net(p, cfg);
  p.allocate();
  Rng rng(7);
  net.init(rng);
  for (Eigen::Index i = 0; i < p.value.size(); ++i) p.value[i] += 0.2 * rng.normal();
  const int B = 2, frame = cfg.height * cfg.width * 3, pixels = cfg.out_height() * cfg.out_width();
  std::vector<uint8_t> images(
      static_cast<size_t>(cfg.cameras * B * frame));  // camera-major, then item
  for (uint8_t& v : images) v = static_cast<uint8_t>(rng.below_modulo(256));
  std::vector<tess::nn::Mat<double>> cols(2, tess::nn::Mat<double>(27, B * pixels));
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < B; ++b)
      tess::nn::im2col_3x3_stride2(images.data() + static_cast<size_t>((c * B + b) * frame),
                                   cfg.height, cfg.width, cols[static_cast<size_t>(c)], b * pixels);
  const tess::nn::Mat<double> R = tess::nn::test::random_mat(rng, cfg.targets, B);
  tess::nn::Mat<double> out;
  net.forward(cols, out);
  p.grad.setZero();
  net.backward(R);
  std::ofstream meta(dir / "meta.txt");
  meta << "config " << cfg.height << " " << cfg.width << " " << cfg.channels << " " << cfg.features
       << " " << cfg.hidden << " " << cfg.targets << "\nbatch " << B << "\n";
  for (const auto& e : p.entries())
    meta << "param " << e.name << " " << e.rows << " " << e.cols << " " << e.offset << "\n";
  std::vector<double> pixels_d(images.begin(), images.end());
  write_bin(dir / "images.bin", pixels_d.data(), pixels_d.size());
  write_bin(dir / "params.bin", p.value.data(), p.size());
  write_bin(dir / "grads.bin", p.grad.data(), p.size());
  write_bin(dir / "out.bin", out.data(), static_cast<size_t>(out.size()));
  write_bin(dir / "r.bin", R.data(), static_cast<size_t>(R.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: policy_export_ref <dir>\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  tess::nn::PolicyConfig c;
  c.obs_tokens = 5;
  c.obs_dim = 6;
  c.levels = {3, 2, 4};
  c.chunk = 6;
  c.width = 16;
  c.heads = 4;
  c.qformer_layers = 2;
  c.head_layers = 2;
  c.mlp_ratio = 2;
  tess::nn::Model<double> m(c);
  Rng rng(2024);
  m.init(rng);
  // Perturb everything (norm gains, biases, embeddings) so no tensor is at a special value.
  for (Eigen::Index i = 0; i < m.params().value.size(); ++i)
    m.params().value[i] += 0.2 * rng.normal();
  const int B = 3;
  tess::nn::FlowBatch<double> fb = tess::nn::test::random_batch(c, B, rng);
  fb.cond.obs_mask = {1, 1, 0, 1, 1, 0, 1, 1, 1, 1, 1, 0, 0, 0, 1};

  m.params().grad.setZero();
  const double loss = m.loss(fb);
  tess::nn::Mat<double> dobs;  // what an encoder trained with the policy receives
  m.backward(fb, 1.0, &dobs);

  std::ofstream meta(dir / "meta.txt");
  meta.precision(17);
  meta << "config " << c.obs_tokens << " " << c.obs_dim << " " << c.proprio_dim << " "
       << c.action_dim << " " << c.chunk << " " << c.width << " " << c.heads << " "
       << c.qformer_layers << " " << c.head_layers << " " << c.mlp_ratio << "\n";
  meta << "levels";
  for (int l : c.levels) meta << " " << l;
  meta << "\nbatch " << B << "\nloss " << loss << "\n";
  for (const auto& e : m.params().entries())
    meta << "param " << e.name << " " << e.rows << " " << e.cols << " " << e.offset << "\n";
  write_bin(dir / "params.bin", m.params().value.data(), m.params().size());
  write_bin(dir / "grads.bin", m.params().grad.data(), m.params().size());
  write_bin(dir / "obs.bin", fb.cond.obs.data(), static_cast<size_t>(fb.cond.obs.size()));
  write_bin(dir / "obs_grad.bin", dobs.data(), static_cast<size_t>(dobs.size()));
  write_bin(dir / "proprio.bin", fb.cond.proprio.data(),
            static_cast<size_t>(fb.cond.proprio.size()));
  write_bin(dir / "actions.bin", fb.actions.data(), static_cast<size_t>(fb.actions.size()));
  write_bin(dir / "noise.bin", fb.noise.data(), static_cast<size_t>(fb.noise.size()));
  write_bin(dir / "t.bin", fb.t.data(), static_cast<size_t>(fb.t.size()));
  std::ofstream ints(dir / "ints.txt");
  ints << "mask";
  for (unsigned char v : fb.cond.obs_mask) ints << " " << static_cast<int>(v);
  ints << "\ninstruction";
  for (int v : fb.cond.instruction) ints << " " << v;
  ints << "\n";
  export_pose_encoder(dir / "pose");
  std::printf("exported %zu parameters in %zu tensors, loss %.17g, to %s\n", m.params().size(),
              m.params().entries().size(), loss, dir.c_str());
  return 0;
}
