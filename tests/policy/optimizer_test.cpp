// AdamW against its formula, weight decay only on matrices, freezing by prefix, clipping, EMA.
#include <gtest/gtest.h>

#include "tess/nn/optimizer.hpp"

namespace tess::nn {
namespace {

struct Two {
  Two() {
    w = p.add("layer.weight", 2, 1, true);
    b = p.add("layer.bias", 1, 1, false);
    p.allocate();
    p.value << 1.0f, -2.0f, 0.5f;
    p.grad << 0.1f, -0.3f, 2.0f;
  }
  Params<float> p;
  size_t w, b;
};

TEST(Optimizer, AdamWFirstStepsMatchTheFormula) {
  Two t;
  AdamWState s;
  AdamWOptions o;
  o.weight_decay = 0.1;
  const std::vector<char> all(2, 1);
  adamw_step(t.p, s, o, all, 0.01, 1.0);
  // First step: m = (1-b1) g, v = (1-b2) g^2, bias-corrected m/sqrt(v) = sign(g).
  EXPECT_NEAR(t.p.value[0], 1.0 * (1 - 0.01 * 0.1) - 0.01, 1e-6);
  EXPECT_NEAR(t.p.value[1], -2.0 * (1 - 0.01 * 0.1) + 0.01, 1e-6);
  EXPECT_NEAR(t.p.value[2], 0.5 - 0.01, 1e-6);  // bias: no decay
  EXPECT_EQ(s.step, 1);
  // Second step with a halved gradient, against the textbook recurrence in double.
  const double g0 = 0.1, g1 = 0.05, b1 = 0.9, b2 = 0.999;
  const double m = b1 * (1 - b1) * g0 + (1 - b1) * g1,
               v = b2 * (1 - b2) * g0 * g0 + (1 - b2) * g1 * g1;
  const double want = (1.0 * (1 - 0.001) - 0.01) * (1 - 0.001) -
                      0.01 * (m / (1 - b1 * b1)) / (std::sqrt(v / (1 - b2 * b2)) + 1e-8);
  t.p.grad[0] = 0.05f;
  adamw_step(t.p, s, o, all, 0.01, 1.0);
  EXPECT_NEAR(t.p.value[0], want, 1e-6);
}

TEST(Optimizer, FrozenEntriesStayAndClippingScales) {
  Two t;
  const std::vector<char> mask = trainable_mask(t.p, {"layer.b"});
  EXPECT_EQ(mask, (std::vector<char>{1, 0}));
  EXPECT_NEAR(grad_norm(t.p, mask), std::sqrt(0.1 * 0.1 + 0.3 * 0.3), 1e-6);
  AdamWState s;
  adamw_step(t.p, s, AdamWOptions{}, mask, 0.01, 0.5);
  EXPECT_EQ(t.p.value[2], 0.5f);
  EXPECT_NE(t.p.value[0], 1.0f);
  // Scaling every gradient by the same factor leaves Adam's first step unchanged (sign only),
  // but the stored moments see the clipped gradient.
  EXPECT_NEAR(s.m[0], 0.1 * 0.1 * 0.5, 1e-7);
}

TEST(Optimizer, EmaStartsAtTheWeightsThenAverages) {
  Eigen::VectorXf ema, w(2);
  w << 1.0f, 2.0f;
  ema_update(ema, w, 0.9);
  EXPECT_EQ(ema, w);
  w << 2.0f, 2.0f;
  ema_update(ema, w, 0.9);
  EXPECT_NEAR(ema[0], 1.1f, 1e-6);
  EXPECT_NEAR(ema[1], 2.0f, 1e-6);
}

}  // namespace
}  // namespace tess::nn
