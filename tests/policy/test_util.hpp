// Test helpers: central finite differences in double precision, random batches, and checks that
// an error is thrown with a given message.
#pragma once
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "tess/nn/model.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn::test {

using MatD = Mat<double>;

inline MatD random_mat(Rng& rng, int rows, int cols, double scale = 1.0) {
  MatD m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

// ||analytic - numeric|| / max(||analytic||, ||numeric||, tiny), numeric by central differences of
// loss() as each entry of x is moved by +-eps.
inline double fd_rel_error(double* x, Eigen::Index n, const std::function<double()>& loss,
                           const double* analytic, double eps = 1e-5) {
  double diff2 = 0, a2 = 0, n2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double keep = x[i];
    x[i] = keep + eps;
    const double lp = loss();
    x[i] = keep - eps;
    const double lm = loss();
    x[i] = keep;
    const double num = (lp - lm) / (2 * eps);
    diff2 += (num - analytic[i]) * (num - analytic[i]);
    a2 += analytic[i] * analytic[i];
    n2 += num * num;
  }
  return std::sqrt(diff2) / std::max({std::sqrt(a2), std::sqrt(n2), 1e-12});
}

// A random batch for config c: obs, proprio, instruction levels, actions, noise and time.
inline FlowBatch<double> random_batch(const PolicyConfig& c, int B, Rng& rng) {
  FlowBatch<double> fb;
  fb.cond.B = B;
  fb.cond.obs = random_mat(rng, c.obs_dim, B * c.obs_tokens);
  fb.cond.proprio = random_mat(rng, c.proprio_dim, B);
  for (int b = 0; b < B; ++b)
    for (int s = 0; s < c.slots(); ++s)
      fb.cond.instruction.push_back(static_cast<int>(rng.below_modulo(c.levels[s])));
  fb.actions = random_mat(rng, c.action_dim, B * c.chunk);
  fb.noise = random_mat(rng, c.action_dim, B * c.chunk);
  fb.t.resize(B);
  for (int b = 0; b < B; ++b) fb.t[b] = rng.uniform();
  return fb;
}

// The same batch in float, for the float model.
inline FlowBatch<float> to_float(const FlowBatch<double>& d) {
  FlowBatch<float> f;
  f.cond.B = d.cond.B;
  f.cond.obs = d.cond.obs.cast<float>();
  f.cond.obs_mask = d.cond.obs_mask;
  f.cond.proprio = d.cond.proprio.cast<float>();
  f.cond.instruction = d.cond.instruction;
  f.actions = d.actions.cast<float>();
  f.noise = d.noise.cast<float>();
  f.t = d.t.cast<float>();
  return f;
}

// Expects f() to throw E with `part` somewhere in its message.
template <class E, class F>
void expect_error(F f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "expected an error containing '" << part << "'";
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

}  // namespace tess::nn::test
