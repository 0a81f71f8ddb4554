// Every layer's backward against central finite differences, in double precision.
#include <gtest/gtest.h>

#include "tess/nn/block.hpp"
#include "tess/nn/embedding.hpp"
#include "tess/nn/loss.hpp"
#include "tess/nn/time_embedding.hpp"
#include "test_util.hpp"

namespace tess::nn {
namespace {

using test::fd_rel_error;
using test::MatD;
using test::random_mat;
constexpr double kTol = 1e-6;

// Checks the gradient of L = sum(forward(X) .* R) with respect to X and to every parameter.
// fwd computes Y from X; bwd accumulates dX (and parameter gradients) given dY = R.
void check_layer(Params<double>& p, MatD& X, const MatD& R,
                 const std::function<void(const MatD&, MatD&)>& fwd,
                 const std::function<void(const MatD&, const MatD&, MatD&)>& bwd,
                 bool check_input = true) {
  MatD Y;
  fwd(X, Y);
  ASSERT_EQ(Y.rows(), R.rows());
  ASSERT_EQ(Y.cols(), R.cols());
  p.grad.setZero();
  MatD dX = MatD::Zero(X.rows(), X.cols());
  bwd(X, R, dX);
  auto loss = [&] {
    MatD Yl;
    fwd(X, Yl);
    return Yl.cwiseProduct(R).sum();
  };
  if (check_input) {
    EXPECT_LT(fd_rel_error(X.data(), X.size(), loss, dX.data()), kTol) << "input gradient";
  }
  for (const ParamEntry& e : p.entries()) {
    const Vec<double> g =
        p.grad.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()));
    EXPECT_LT(fd_rel_error(p.value.data() + e.offset, static_cast<Eigen::Index>(e.size()), loss,
                           g.data()),
              kTol)
        << e.name;
    EXPECT_GT(g.norm(), 0.0) << e.name << " got no gradient";
  }
}

// Gives every parameter (including norm gains and biases) a random value, so nothing is trivial.
void randomize(Params<double>& p, Rng& rng) {
  for (Eigen::Index i = 0; i < p.value.size(); ++i) p.value[i] = 0.5 * rng.normal();
}

TEST(Layers, LinearGradient) {
  Rng rng(1);
  Params<double> p;
  Linear<double> lin(p, "lin", 5, 4);
  p.allocate();
  randomize(p, rng);
  MatD X = random_mat(rng, 5, 6), R = random_mat(rng, 4, 6);
  check_layer(
      p, X, R, [&](const MatD& x, MatD& y) { lin.forward(x, y); },
      [&](const MatD& x, const MatD& dy, MatD& dx) { lin.backward(x, dy, &dx); });
}

TEST(Layers, LinearMatchesDefinition) {
  Rng rng(2);
  Params<double> p;
  Linear<double> lin(p, "lin", 3, 2);
  p.allocate();
  randomize(p, rng);
  MatD X = random_mat(rng, 3, 4), Y;
  lin.forward(X, Y);
  const MatD want = (p.w(0) * X).colwise() + p.w(1).col(0);
  EXPECT_LT((Y - want).norm(), 1e-12);
}

TEST(Layers, LayerNormGradient) {
  Rng rng(3);
  Params<double> p;
  LayerNorm<double> ln(p, "ln", 6);
  p.allocate();
  randomize(p, rng);
  MatD X = random_mat(rng, 6, 5, 2.0), R = random_mat(rng, 6, 5);
  check_layer(
      p, X, R, [&](const MatD& x, MatD& y) { ln.forward(x, y); },
      [&](const MatD&, const MatD& dy, MatD& dx) { ln.backward(dy, dx); });
}

TEST(Layers, LayerNormNormalises) {
  Rng rng(4);
  Params<double> p;
  LayerNorm<double> ln(p, "ln", 8);
  p.allocate();
  ln.init();
  MatD X = random_mat(rng, 8, 3, 5.0), Y;
  X.array() += 7.0;
  ln.forward(X, Y);
  for (int n = 0; n < 3; ++n) {
    EXPECT_NEAR(Y.col(n).mean(), 0.0, 1e-12);
    EXPECT_NEAR(Y.col(n).squaredNorm() / 8, 1.0, 1e-4);  // eps 1e-5 shrinks it a little
  }
}

TEST(Layers, GeluGradientAndValues) {
  Rng rng(5);
  Params<double> p;
  p.allocate();
  MatD X = random_mat(rng, 4, 7, 2.0), R = random_mat(rng, 4, 7);
  check_layer(
      p, X, R, [&](const MatD& x, MatD& y) { gelu_forward(x, y); },
      [&](const MatD& x, const MatD& dy, MatD& dx) { gelu_backward(x, dy, dx); });
  MatD x(1, 3), y;
  x << -3.0, 0.0, 1.0;
  gelu_forward(x, y);
  EXPECT_NEAR(y(0, 0), -0.0036373920817729, 1e-12);  // torch.nn.functional.gelu(approximate="tanh")
  EXPECT_EQ(y(0, 1), 0.0);
  EXPECT_NEAR(y(0, 2), 0.8411919906082768, 1e-12);
}

TEST(Layers, MlpGradient) {
  Rng rng(6);
  Params<double> p;
  Mlp<double> mlp(p, "mlp", 4, 8, 3);
  p.allocate();
  randomize(p, rng);
  MatD X = random_mat(rng, 4, 5), R = random_mat(rng, 3, 5);
  check_layer(
      p, X, R, [&](const MatD& x, MatD& y) { mlp.forward(x, y); },
      [&](const MatD& x, const MatD& dy, MatD& dx) { mlp.backward(x, dy, dx); });
}

TEST(Layers, SelfAttentionGradient) {
  Rng rng(7);
  Params<double> p;
  Attention<double> att(p, "att", 8, 8, 2);
  p.allocate();
  randomize(p, rng);
  const int B = 3;
  MatD X = random_mat(rng, 8, B * 4), R = random_mat(rng, 8, B * 4);
  check_layer(
      p, X, R, [&](const MatD& x, MatD& y) { att.forward(x, x, B, nullptr, y); },
      [&](const MatD& x, const MatD& dy, MatD& dx) { att.backward(x, x, B, dy, dx, dx); });
}

TEST(Layers, CrossAttentionWithMaskGradient) {
  Rng rng(8);
  Params<double> p;
  Attention<double> att(p, "att", 8, 6, 4);
  p.allocate();
  randomize(p, rng);
  const int B = 2, Tq = 3, Tk = 5;
  MatD X = random_mat(rng, 8, B * Tq), R = random_mat(rng, 8, B * Tq),
       ctx = random_mat(rng, 6, B * Tk);
  const std::vector<unsigned char> mask = {1, 0, 1, 1, 0, 0, 0, 1, 1, 1};
  auto fwd = [&](MatD& y) { att.forward(X, ctx, B, mask.data(), y); };
  MatD Y;
  fwd(Y);
  p.grad.setZero();
  MatD dX = MatD::Zero(X.rows(), X.cols()), dctx = MatD::Zero(ctx.rows(), ctx.cols());
  att.backward(X, ctx, B, R, dX, dctx);
  auto loss = [&] {
    MatD y;
    fwd(y);
    return y.cwiseProduct(R).sum();
  };
  EXPECT_LT(fd_rel_error(X.data(), X.size(), loss, dX.data()), kTol);
  EXPECT_LT(fd_rel_error(ctx.data(), ctx.size(), loss, dctx.data()), kTol);
  const Vec<double> g = p.grad;
  EXPECT_LT(fd_rel_error(p.value.data(), p.value.size(), loss, g.data()), kTol);
  // Masked keys get no gradient and do not change the output.
  for (int j = 0; j < B * Tk; ++j)
    if (!mask[j]) {
      EXPECT_EQ(dctx.col(j).norm(), 0.0) << "key " << j;
    }
  ctx.col(1).setConstant(100.0);
  MatD Y2;
  fwd(Y2);
  EXPECT_LT((Y2 - Y).norm(), 1e-12);
}

TEST(Layers, AttentionRejectsFullyMaskedItem) {
  Params<double> p;
  Attention<double> att(p, "att", 4, 4, 2);
  p.allocate();
  MatD X = MatD::Ones(4, 4), Y;
  const std::vector<unsigned char> mask = {1, 0, 0, 0};  // item 1 has no key left
  EXPECT_THROW(att.forward(X, X, 2, mask.data(), Y), std::invalid_argument);
  Params<double> q;
  EXPECT_THROW(Attention<double>(q, "bad", 6, 6, 4), std::invalid_argument);
}

// The blocks use the residual forms (forward_add) and overwrite a gradient instead of adding to
// a zeroed one; both must agree with the plain forms checked above.
TEST(Layers, ResidualAndOverwriteFormsMatchPlainForms) {
  Rng rng(11);
  Params<double> p;
  Linear<double> lin(p, "lin", 8, 8);
  Mlp<double> mlp(p, "mlp", 8, 16, 8);
  Attention<double> att(p, "att", 8, 8, 2);
  p.allocate();
  randomize(p, rng);
  const int B = 2;
  const MatD X = random_mat(rng, 8, B * 3), dY = random_mat(rng, 8, B * 3),
             Y0 = random_mat(rng, 8, B * 3);
  using Fwd = std::function<void(MatD&, bool)>;
  using Bwd = std::function<void(MatD&, bool)>;
  const std::vector<std::pair<Fwd, Bwd>> layers = {
      {[&](MatD& y, bool add) { add ? lin.forward_add(X, y) : lin.forward(X, y); },
       [&](MatD& dx, bool over) { lin.backward(X, dY, &dx, over); }},
      {[&](MatD& y, bool add) { add ? mlp.forward_add(X, y) : mlp.forward(X, y); },
       [&](MatD& dx, bool over) { mlp.backward(X, dY, dx, over); }},
      {[&](MatD& y, bool add) {
         add ? att.forward_add(X, X, B, nullptr, y) : att.forward(X, X, B, nullptr, y);
       },
       [&](MatD& dx, bool over) { att.backward(X, X, B, dY, dx, dx, over); }},
  };
  for (size_t i = 0; i < layers.size(); ++i) {
    MatD plain, added = Y0;
    layers[i].first(plain, false);
    layers[i].first(added, true);
    EXPECT_LT((added - Y0 - plain).norm(), 1e-12 * plain.norm()) << "layer " << i;
    MatD accumulated = MatD::Zero(X.rows(), X.cols()),
         overwritten = random_mat(rng, X.rows(), X.cols());
    layers[i].second(accumulated, false);
    layers[i].second(overwritten, true);
    EXPECT_LT((overwritten - accumulated).norm(), 1e-12 * accumulated.norm()) << "layer " << i;
  }
}

TEST(Layers, EmbeddingGradient) {
  Rng rng(9);
  Params<double> p;
  Embedding<double> emb(p, "emb", 4, 3);
  p.allocate();
  randomize(p, rng);
  const std::vector<int> idx = {2, 0, 2, 1};
  MatD X = MatD::Zero(4, 4), R = random_mat(rng, 4, 4);
  check_layer(
      p, X, R,
      [&](const MatD& x, MatD& y) {
        y = x;
        emb.forward_add(idx, y);
      },
      [&](const MatD&, const MatD& dy, MatD& dx) {
        emb.backward(idx, dy);
        dx += dy;
      });
}

TEST(Layers, TimeEmbeddingGradient) {
  Rng rng(10);
  Params<double> p;
  TimeEmbedding<double> te(p, "time", 8);
  p.allocate();
  randomize(p, rng);
  Vec<double> t(3);
  t << 0.0, 0.37, 1.0;
  MatD dummy(1, 3), R = random_mat(rng, 8, 3);
  check_layer(
      p, dummy, R, [&](const MatD&, MatD& y) { te.forward(t, y); },
      [&](const MatD&, const MatD& dy, MatD&) { te.backward(dy); }, false);
  // Nearby times give distinct features, far enough apart for 10 Euler steps.
  MatD F;
  Vec<double> t2(2);
  t2 << 0.5, 0.6;
  sinusoid_features(t2, 8, F);
  EXPECT_GT((F.col(0) - F.col(1)).norm(), 0.5);
}

TEST(Layers, BlockGradient) {
  Rng rng(11);
  Params<double> p;
  Block<double> block(p, "blk", 8, 2, 16);
  p.allocate();
  randomize(p, rng);
  const int B = 2, T = 3, Tk = 4;
  MatD X = random_mat(rng, 8, B * T), R = random_mat(rng, 8, B * T),
       ctx = random_mat(rng, 8, B * Tk);
  const std::vector<unsigned char> mask = {1, 1, 0, 1, 0, 1, 1, 1};
  MatD dctx = MatD::Zero(8, B * Tk);
  check_layer(
      p, X, R, [&](const MatD& x, MatD& y) { block.forward(x, ctx, B, mask.data(), y); },
      [&](const MatD&, const MatD& dy, MatD& dx) {
        dx = dy;  // the block's backward is in place
        block.backward(ctx, B, dx, dctx);
      });
  auto loss = [&] {
    MatD y;
    block.forward(X, ctx, B, mask.data(), y);
    return y.cwiseProduct(R).sum();
  };
  EXPECT_LT(fd_rel_error(ctx.data(), ctx.size(), loss, dctx.data()), kTol);
}

TEST(Layers, MseGradient) {
  Rng rng(12);
  MatD pred = random_mat(rng, 3, 4), target = random_mat(rng, 3, 4), d;
  mse_backward(pred, target, d);
  auto loss = [&] { return mse_forward(pred, target); };
  EXPECT_LT(fd_rel_error(pred.data(), pred.size(), loss, d.data()), kTol);
  EXPECT_NEAR(mse_forward(pred, pred), 0.0, 0.0);
}

}  // namespace
}  // namespace tess::nn
