// The whole network's gradient against finite differences, and its input validation.
#include <gtest/gtest.h>

#include "test_util.hpp"

namespace tess::nn {
namespace {

using test::expect_error;
using test::random_batch;

PolicyConfig tiny_config() {
  PolicyConfig c;
  c.obs_tokens = 3;
  c.obs_dim = 4;
  c.levels = {2, 3};
  c.proprio_dim = 5;
  c.action_dim = 3;
  c.chunk = 4;
  c.width = 8;
  c.heads = 2;
  c.qformer_layers = 2;
  c.head_layers = 2;
  c.mlp_ratio = 2;
  return c;
}

TEST(Model, WholeGradientMatchesFiniteDifferences) {
  const PolicyConfig c = tiny_config();
  Model<double> m(c);
  Rng rng(21);
  m.init(rng);
  // Non-trivial norm gains and biases, so every parameter takes part.
  for (Eigen::Index i = 0; i < m.params().value.size(); ++i)
    m.params().value[i] += 0.3 * rng.normal();
  FlowBatch<double> fb = random_batch(c, 3, rng);
  fb.cond.obs_mask = {1, 0, 1, 1, 1, 1, 0, 0, 1};
  m.params().grad.setZero();
  m.loss(fb);
  m.backward(fb);
  const Vec<double> g = m.params().grad;
  auto loss = [&] { return m.loss(fb); };
  for (const ParamEntry& e : m.params().entries()) {
    const double err =
        test::fd_rel_error(m.params().value.data() + e.offset, static_cast<Eigen::Index>(e.size()),
                           loss, g.data() + e.offset);
    EXPECT_LT(err, 1e-6) << e.name;
    EXPECT_GT(
        g.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size())).norm(),
        0.0)
        << e.name << " got no gradient";
  }
}

// The gradient with respect to the observation tokens, which an encoder trained with the policy
// receives; masked tokens get none.
TEST(Model, ObservationGradientMatchesFiniteDifferences) {
  const PolicyConfig c = tiny_config();
  Model<double> m(c);
  Rng rng(25);
  m.init(rng);
  FlowBatch<double> fb = random_batch(c, 3, rng);
  fb.cond.obs_mask = {1, 0, 1, 1, 1, 1, 0, 0, 1};
  m.params().grad.setZero();
  m.loss(fb);
  Mat<double> dobs;
  m.backward(fb, 0.5, &dobs);
  ASSERT_EQ(dobs.rows(), c.obs_dim);
  ASSERT_EQ(dobs.cols(), 3 * c.obs_tokens);
  const Mat<double> half = 0.5 * dobs;  // backward's scale multiplies it
  auto loss = [&] { return 0.25 * m.loss(fb); };
  EXPECT_LT(test::fd_rel_error(fb.cond.obs.data(), fb.cond.obs.size(), loss, half.data()), 1e-6);
  EXPECT_GT(dobs.col(0).norm(), 0.0);
  EXPECT_EQ(dobs.col(1).norm(), 0.0) << "a masked token";
}

TEST(Model, FloatAndDoubleAgree) {
  const PolicyConfig c = tiny_config();
  Model<double> md(c);
  Model<float> mf(c);
  Rng rng(22);
  md.init(rng);
  mf.params().value = md.params().value.cast<float>();
  const FlowBatch<double> fd = random_batch(c, 2, rng);
  const FlowBatch<float> ff = test::to_float(fd);
  EXPECT_NEAR(md.loss(fd), mf.loss(ff), 1e-5);
  // The float model runs its GEMMs in oneDNN, the double one in Eigen: every gradient agrees.
  md.params().grad.setZero();
  mf.params().grad.setZero();
  md.backward(fd);
  mf.backward(ff);
  for (const ParamEntry& e : md.params().entries()) {
    const auto seg = [&](const auto& v) {
      return v.segment(static_cast<Eigen::Index>(e.offset), static_cast<Eigen::Index>(e.size()));
    };
    const Vec<double> gd = seg(md.params().grad),
                      gf = seg(mf.params().grad).template cast<double>();
    EXPECT_LT((gf - gd).norm(), 1e-4 * std::max(gd.norm(), 1e-3)) << e.name;
  }
}

TEST(Model, RejectsBadInputsWithTheirName) {
  const PolicyConfig c = tiny_config();
  Model<double> m(c);
  Rng rng(23);
  m.init(rng);
  FlowBatch<double> fb = random_batch(c, 2, rng);
  fb.cond.instruction[1] = 3;  // slot 1 has levels 0..2
  expect_error<std::invalid_argument>([&] { m.loss(fb); }, "instruction slot 1");
  fb = random_batch(c, 2, rng);
  fb.cond.obs.conservativeResize(c.obs_dim, 5);
  expect_error<std::invalid_argument>([&] { m.loss(fb); }, "obs has shape 4x5");
  PolicyConfig bad = c;
  bad.levels = {2, 0};
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(Model, NonFiniteIsReportedWithTheLayer) {
  const PolicyConfig c = tiny_config();
  Model<double> m(c);
  Rng rng(24);
  m.init(rng);
  FlowBatch<double> fb = random_batch(c, 2, rng);
  // Poison one weight of the second head block: the error must name that block.
  const ParamEntry* e = nullptr;
  for (const ParamEntry& x : m.params().entries())
    if (x.name == "head.1.mlp.fc1.weight") e = &x;
  ASSERT_NE(e, nullptr);
  m.params().value[static_cast<Eigen::Index>(e->offset)] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(std::isfinite(m.loss(fb)));
  m.set_check_finite(true);
  expect_error<NonFiniteError>([&] { m.loss(fb); }, "head.1 output");
}

}  // namespace
}  // namespace tess::nn
