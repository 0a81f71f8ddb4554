// fit(): penalised binomial maximum likelihood by Newton's method (IRLS) in Eigen, standard
// errors from the inverse of the penalised Fisher information at the optimum.
//   N  rows (evaluated tuples over all sets), F  features
#include <cmath>
#include <cstdio>
#include <sstream>

#include "tess/base/eigen.hpp"
#include "tess/design/coverage_model.hpp"

namespace tess::design {

namespace {

double sigmoid(double z) {
  return z >= 0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

// log(1 + e^z) without overflow.
double softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }

}  // namespace

double CoverageModel::se(size_t i) const {
  const size_t F = weights.size();
  return std::sqrt(std::max(0.0, covariance[i * F + i]));
}

std::vector<std::string> CoverageModel::unobserved_in(const TupleFeatures& f) const {
  std::vector<std::string> out;
  for (size_t i = 0; i < observed.size() && i < f.x.size(); ++i)
    if (!observed[i] && f.x[i] != 0) out.push_back(names[i]);
  return out;
}

CoverageModel fit(const Space& s, const std::vector<MeasuredSet>& sets, const FitOptions& options) {
  if (sets.empty()) throw DesignError("fit: give at least one result");
  if (!(options.ridge >= 0) || !std::isfinite(options.ridge))
    throw DesignError("fit: ridge must be a finite number, 0 or more");
  const size_t k = s.factors.size(), F = feature_count(k);
  std::vector<std::string> factor_names;
  for (const Factor& f : s.factors) factor_names.push_back(f.name);

  // X: N x F features; n: episodes, y: successes per row.
  std::vector<std::vector<double>> rows;
  std::vector<double> n, y;
  std::vector<size_t> set_of;  // each row's set
  CoverageModel m;
  for (const MeasuredSet& set : sets) {
    CoverageCounts counts(s, set.train);
    for (const MeasuredTuple& t : set.tested) {
      if (t.episodes <= 0) continue;
      rows.push_back(counts.features(t.tuple).x);
      n.push_back(t.episodes);
      y.push_back(t.successes);
      set_of.push_back(static_cast<size_t>(&set - sets.data()));
      m.episodes += t.episodes;
      m.successes += t.successes;
    }
  }
  if (rows.empty()) throw DesignError("fit: the results hold no evaluated episodes");
  const long N = static_cast<long>(rows.size());
  Eigen::MatrixXd X(N, F);
  for (long r = 0; r < N; ++r)
    for (size_t c = 0; c < F; ++c) X(r, c) = rows[r][c];
  Eigen::VectorXd nv = Eigen::Map<Eigen::VectorXd>(n.data(), N),
                  yv = Eigen::Map<Eigen::VectorXd>(y.data(), N);
  Eigen::VectorXd penalty = Eigen::VectorXd::Constant(F, options.ridge);
  penalty(0) = 0;
  // A tiny floor keeps the Hessian invertible when a feature is constant (e.g. no level is
  // ever unseen) and the ridge is 0; it moves no weight that the data determine.
  Eigen::VectorXd floor_penalty = Eigen::VectorXd::Constant(F, 1e-9);

  // Start from the pooled rate so the first Newton step is small.
  Eigen::VectorXd w = Eigen::VectorXd::Zero(F);
  double pooled = (yv.sum() + 0.5) / (nv.sum() + 1.0);
  w(0) = std::log(pooled / (1 - pooled));
  auto objective = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd z = X * v;
    double ll = 0;
    for (long r = 0; r < N; ++r) ll += yv(r) * z(r) - nv(r) * softplus(z(r));
    return ll - 0.5 * (penalty.array() * v.array().square()).sum();
  };
  Eigen::MatrixXd H(F, F);
  bool converged = false;
  double current = objective(w);
  for (m.iterations = 1; m.iterations <= options.max_iterations; ++m.iterations) {
    Eigen::VectorXd z = X * w, p(N), weight(N);
    for (long r = 0; r < N; ++r) {
      p(r) = sigmoid(z(r));
      weight(r) = nv(r) * p(r) * (1 - p(r));
    }
    Eigen::VectorXd gradient = X.transpose() * (yv - nv.cwiseProduct(p)) - penalty.cwiseProduct(w);
    H = X.transpose() * weight.asDiagonal() * X;
    H.diagonal() += penalty + floor_penalty;
    Eigen::VectorXd step = H.ldlt().solve(gradient);
    // Halve the step until the penalised likelihood does not fall (Newton can overshoot
    // on nearly separated data).
    double t = 1;
    Eigen::VectorXd next = w + step;
    double value = objective(next);
    while (value < current - 1e-12 && t > 1e-6) {
      t /= 2;
      next = w + t * step;
      value = objective(next);
    }
    w = next;
    const double change = t * step.lpNorm<Eigen::Infinity>();
    current = value;
    if (!w.allFinite()) break;
    if (change < 1e-9) {
      converged = true;
      break;
    }
  }
  if (!converged)
    throw DesignError("fit: Newton's method did not converge in " +
                      std::to_string(options.max_iterations) +
                      " iterations; raise ridge (the data may separate successes from failures)");
  // The covariance at the optimum, and each set's summed residual R and binomial variance V.
  std::vector<double> residual(sets.size(), 0.0), variance(sets.size(), 0.0);
  {
    Eigen::VectorXd z = X * w, weight(N);
    for (long r = 0; r < N; ++r) {
      double p = sigmoid(z(r));
      weight(r) = nv(r) * p * (1 - p);
      residual[set_of[r]] += yv(r) - nv(r) * p;
      variance[set_of[r]] += weight(r);
    }
    H = X.transpose() * weight.asDiagonal() * X;
    H.diagonal() += penalty + floor_penalty;
  }
  // With a shift u of the set's logits, R has variance V + tau^2 V^2 to first order. The fitted
  // intercept takes one degree of freedom of the S residuals (they sum to about 0).
  double excess = 0, scale = 0;
  size_t used = 0;
  for (size_t i = 0; i < sets.size(); ++i)
    if (variance[i] > 0) {
      excess += residual[i] * residual[i];
      scale += variance[i] * variance[i];
      ++used;
    }
  if (used >= 2 && scale > 0) {
    excess = excess * static_cast<double>(used) / static_cast<double>(used - 1);
    for (double v : variance) excess -= v;
    m.run_spread = std::sqrt(std::max(0.0, excess / scale));
  }
  Eigen::MatrixXd cov = H.ldlt().solve(Eigen::MatrixXd::Identity(F, F));
  m.factors = factor_names;
  m.names = feature_names(factor_names);
  m.weights.assign(w.data(), w.data() + F);
  m.observed.assign(F, false);
  for (long r = 0; r < N; ++r)
    for (size_t c = 0; c < F; ++c) m.observed[c] = m.observed[c] || X(r, c) != 0;
  m.covariance.resize(F * F);
  for (size_t i = 0; i < F; ++i)
    for (size_t j = 0; j < F; ++j) m.covariance[i * F + j] = cov(i, j);
  m.ridge = options.ridge;
  m.sets = static_cast<int>(sets.size());
  m.tuples = static_cast<int>(N);
  m.log_likelihood = current + 0.5 * (penalty.array() * w.array().square()).sum();
  return m;
}

std::string summary(const CoverageModel& m) {
  std::ostringstream out;
  out << "coverage model over (";
  for (size_t f = 0; f < m.factors.size(); ++f) out << (f ? ", " : "") << m.factors[f];
  char line[160];
  std::snprintf(line, sizeof line,
                "): %d sets, %d tuples, %ld episodes (%.1f%% success), ridge %g\n", m.sets,
                m.tuples, m.episodes, m.episodes ? 100.0 * m.successes / m.episodes : 0.0, m.ridge);
  out << line;
  std::snprintf(line, sizeof line, "  log-likelihood %.2f after %d Newton steps\n",
                m.log_likelihood, m.iterations);
  out << line;
  std::snprintf(line, sizeof line,
                "  spread between runs: %.3f (sd of a set's shift on the logit scale)\n",
                m.run_spread);
  out << line;
  size_t width = 7;
  for (const std::string& n : m.names) width = std::max(width, n.size());
  std::snprintf(line, sizeof line, "  %-*s %8s %8s %7s\n", static_cast<int>(width), "feature",
                "weight", "se", "z");
  out << line;
  for (size_t i = 0; i < m.weights.size(); ++i) {
    double se = m.se(i);
    std::snprintf(line, sizeof line, "  %-*s %8.3f %8.3f %7.2f", static_cast<int>(width),
                  m.names[i].c_str(), m.weights[i], se, se > 0 ? m.weights[i] / se : 0.0);
    out << line << (i < m.observed.size() && !m.observed[i] ? "  no data" : "") << "\n";
  }
  return out.str();
}

}  // namespace tess::design
