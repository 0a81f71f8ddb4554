// The stage NLP's terms (objective pieces and constraint rows over a few variables), their
// analytic derivatives assembled into sparse triplets, and central finite-difference twins.
#include "tess/planner/path_nlp.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace tess::planner {

namespace {

constexpr double kInf = 2e19;  // beyond Ipopt's nlp_upper_bound_inf

double pow8(double x) {
  const double x2 = x * x, x4 = x2 * x2;
  return x4 * x4;
}

}  // namespace

void clearance_derivatives(const Obstacle& o, const std::array<double, 3>& p, double& value,
                           Eigen::Vector3d& grad, Eigen::Matrix3d& hess) {
  const double dx = p[0] - o.cx, dy = p[1] - o.cy, t = (p[2] - o.low) / o.top;
  // f and its derivatives first, then the log.
  double f = pow8(t);
  Eigen::Vector3d df(0, 0, 8 * std::pow(t, 7) / o.top);
  Eigen::Matrix3d ddf = Eigen::Matrix3d::Zero();
  ddf(2, 2) = 56 * std::pow(t, 6) / (o.top * o.top);
  if (o.round) {
    const double a2 = o.a * o.a, s = (dx * dx + dy * dy) / a2;
    f += s * s * s * s;
    const double s2 = s * s, s3 = s2 * s;
    df.x() = 8 * s3 * dx / a2;
    df.y() = 8 * s3 * dy / a2;
    ddf(0, 0) = 8 * s3 / a2 + 48 * s2 * dx * dx / (a2 * a2);
    ddf(1, 1) = 8 * s3 / a2 + 48 * s2 * dy * dy / (a2 * a2);
    ddf(0, 1) = ddf(1, 0) = 48 * s2 * dx * dy / (a2 * a2);
  } else {
    const double c = std::cos(o.yaw), s = std::sin(o.yaw);
    const double u = (c * dx + s * dy) / o.a, v = (-s * dx + c * dy) / o.b;
    f += pow8(u) + pow8(v);
    const double fu = 8 * std::pow(u, 7) / o.a, fv = 8 * std::pow(v, 7) / o.b;
    const double fuu = 56 * std::pow(u, 6) / (o.a * o.a), fvv = 56 * std::pow(v, 6) / (o.b * o.b);
    const Eigen::Vector2d eu(c, s), ev(-s, c);
    df.head<2>() = fu * eu + fv * ev;
    ddf.topLeftCorner<2, 2>() = fuu * eu * eu.transpose() + fvv * ev * ev.transpose();
  }
  if (!(f > 0)) {
    value = -std::numeric_limits<double>::infinity();
    grad.setZero();
    hess.setZero();
    return;
  }
  value = std::log(f);
  grad = df / f;
  hess = ddf / f - grad * grad.transpose();
}

double clearance(const Obstacle& o, const std::array<double, 3>& p) {
  double v;
  Eigen::Vector3d g;
  Eigen::Matrix3d h;
  clearance_derivatives(o, p, v, g, h);
  return v;
}

PathNlp::PathNlp(std::vector<Leg> legs, const Limits& limits)
    : legs_(std::move(legs)), limits_(limits) {
  if (legs_.empty()) throw std::invalid_argument("path nlp: no legs");
  int knots = 0;
  for (std::size_t l = 0; l < legs_.size(); ++l) {
    const Leg& leg = legs_[l];
    if (leg.knots < 3 || !(leg.dt > 0) || leg.corridor_from < 1 || leg.corridor_from > leg.knots)
      throw std::invalid_argument("path nlp: leg " + std::to_string(l) +
                                  " needs >= 3 knots, dt > 0 and corridor_from in [1, knots]");
    offset_.push_back(knots);
    knots += leg.knots;
  }
  n_ = kDims * knots;
  add_terms();
  index_derivatives();
}

void PathNlp::add_squares(int row, const std::vector<int>& knot, const std::vector<double>& coef,
                          int dim0, int dims, double scale) {
  Term t;
  t.kind = Term::squares;
  t.row = row;
  t.coef = coef;
  t.dims = dims;
  t.scale = scale;
  for (int d = dim0; d < dim0 + dims; ++d)
    for (int k : knot) t.vars.push_back(var(k, d));
  terms_.push_back(std::move(t));
}

void PathNlp::add_terms() {
  auto add_row = [this](double lo, double hi) {
    g_lo_.push_back(lo);
    g_hi_.push_back(hi);
    return m_++;
  };
  for (std::size_t l = 0; l < legs_.size(); ++l) {
    const Leg& leg = legs_[l];
    const int o = offset_[l], N = leg.knots;
    const double h = leg.dt;
    // Second differences with a resting ghost knot beyond each end: q[-1] = q[0], q[N] = q[N-1].
    for (int k = 0; k < N; ++k) {
      std::vector<int> kn;
      std::vector<double> c;
      if (k == 0) {
        kn = {o, o + 1}, c = {-1, 1};
      } else if (k == N - 1) {
        kn = {o + N - 2, o + N - 1}, c = {1, -1};
      } else {
        kn = {o + k - 1, o + k, o + k + 1}, c = {1, -2, 1};
      }
      const double h3 = h * h * h, amax = limits_.max_accel * h * h;
      add_squares(-1, kn, c, 0, 3, 1 / h3);
      add_squares(-1, kn, c, 3, 1, limits_.yaw_weight / h3);
      add_squares(add_row(-kInf, 1), kn, c, 0, 3, 1 / (amax * amax));
    }
    for (int k = 0; k + 1 < N; ++k) {
      const double vmax = limits_.max_speed * h;
      add_squares(add_row(-kInf, 1), {o + k, o + k + 1}, {-1, 1}, 0, 3, 1 / (vmax * vmax));
      Term t;
      t.kind = Term::linear;
      const double w = limits_.max_yaw_rate * h;
      t.row = add_row(-w, w);
      t.vars = {var(o + k, 3), var(o + k + 1, 3)};
      t.coef = {-1, 1};
      terms_.push_back(std::move(t));
    }
    for (int k = 1; k < leg.corridor_from; ++k)
      for (const Obstacle& ob : leg.obstacles) {
        Term t;
        t.kind = Term::clear;
        t.row = add_row(0, kInf);
        t.vars = {var(o + k, 0), var(o + k, 1), var(o + k, 2)};
        t.obstacle = ob;
        terms_.push_back(std::move(t));
      }
  }
}

void PathNlp::index_derivatives() {
  std::map<std::pair<int, int>, int> jac, hess;
  auto entry = [](std::map<std::pair<int, int>, int>& mp, int r, int c, std::vector<int>& rows,
                  std::vector<int>& cols) {
    auto [it, fresh] = mp.try_emplace({r, c}, static_cast<int>(rows.size()));
    if (fresh) {
      rows.push_back(r);
      cols.push_back(c);
    }
    return it->second;
  };
  for (Term& t : terms_) {
    const int nv = static_cast<int>(t.vars.size());
    if (t.row >= 0)
      for (int v : t.vars) t.jac_at.push_back(entry(jac, t.row, v, jac_row_, jac_col_));
    if (t.kind == Term::linear) continue;
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j <= i; ++j) {
        const int r = std::max(t.vars[i], t.vars[j]), c = std::min(t.vars[i], t.vars[j]);
        // Squares couple only variables of the same dimension.
        const bool zero = t.kind == Term::squares && (r - c) % kDims != 0;
        t.hess_at.push_back(zero ? -1 : entry(hess, r, c, hess_row_, hess_col_));
      }
  }
}

void PathNlp::bounds(double* x_lo, double* x_hi, double* g_lo, double* g_hi) const {
  for (std::size_t l = 0; l < legs_.size(); ++l) {
    const Leg& leg = legs_[l];
    for (int k = 0; k < leg.knots; ++k)
      for (int d = 0; d < kDims; ++d) {
        const int i = var(offset_[l] + k, d);
        if (k == 0) {
          x_lo[i] = x_hi[i] = leg.start[d];
        } else if (k == leg.knots - 1) {
          x_lo[i] = x_hi[i] = leg.end[d];
        } else if (k == leg.corridor_from) {
          x_lo[i] = leg.via_lo[d], x_hi[i] = leg.via_hi[d];
        } else if (k > leg.corridor_from) {
          x_lo[i] = leg.corridor_lo[d], x_hi[i] = leg.corridor_hi[d];
        } else {
          x_lo[i] = leg.lo[d], x_hi[i] = leg.hi[d];
        }
      }
  }
  for (int r = 0; r < m_; ++r) g_lo[r] = g_lo_[r], g_hi[r] = g_hi_[r];
}

std::vector<double> PathNlp::initial() const {
  std::vector<double> x(n_);
  for (std::size_t l = 0; l < legs_.size(); ++l) {
    const Leg& leg = legs_[l];
    const bool given = static_cast<int>(leg.guess.size()) == leg.knots;
    for (int k = 0; k < leg.knots; ++k) {
      const double s = static_cast<double>(k) / (leg.knots - 1);
      for (int d = 0; d < kDims; ++d) {
        double v = given ? leg.guess[k][d] : (1 - s) * leg.start[d] + s * leg.end[d];
        if (k == 0) v = leg.start[d];
        if (k == leg.knots - 1) v = leg.end[d];
        x[var(offset_[l] + k, d)] = v;
      }
    }
  }
  return x;
}

double PathNlp::eval(const Term& t, const double* x, Eigen::VectorXd* grad,
                     Eigen::MatrixXd* hess) const {
  const int nv = static_cast<int>(t.vars.size());
  if (grad) grad->setZero(nv);
  if (hess) hess->setZero(nv, nv);
  if (t.kind == Term::linear) {
    double v = 0;
    for (int j = 0; j < nv; ++j) {
      v += t.coef[j] * x[t.vars[j]];
      if (grad) (*grad)[j] = t.coef[j];
    }
    return v;
  }
  if (t.kind == Term::clear) {
    double v;
    Eigen::Vector3d g;
    Eigen::Matrix3d h;
    clearance_derivatives(t.obstacle, {x[t.vars[0]], x[t.vars[1]], x[t.vars[2]]}, v, g, h);
    // Element by element: GCC 12 warns falsely about a 512-bit load of a Vector3d otherwise.
    for (int i = 0; i < 3; ++i) {
      if (grad) (*grad)[i] = g[i];
      if (hess)
        for (int j = 0; j < 3; ++j) (*hess)(i, j) = h(i, j);
    }
    return v;
  }
  // squares: vars are dims blocks of nk knots each.
  const int nk = nv / t.dims;
  double v = 0;
  for (int d = 0; d < t.dims; ++d) {
    double a = 0;
    for (int j = 0; j < nk; ++j) a += t.coef[j] * x[t.vars[d * nk + j]];
    v += t.scale * a * a;
    for (int j = 0; j < nk; ++j) {
      if (grad) (*grad)[d * nk + j] = 2 * t.scale * a * t.coef[j];
      if (hess)
        for (int i = 0; i < nk; ++i)
          (*hess)(d * nk + j, d * nk + i) = 2 * t.scale * t.coef[j] * t.coef[i];
    }
  }
  return v;
}

double PathNlp::f(const double* x) const {
  double v = 0;
  for (const Term& t : terms_)
    if (t.row < 0) v += eval(t, x, nullptr, nullptr);
  return v;
}

void PathNlp::grad_f(const double* x, double* grad) const {
  std::fill(grad, grad + n_, 0.0);
  Eigen::VectorXd gl;
  for (const Term& t : terms_) {
    if (t.row >= 0) continue;
    eval(t, x, &gl, nullptr);
    for (std::size_t j = 0; j < t.vars.size(); ++j) grad[t.vars[j]] += gl[j];
  }
}

void PathNlp::g(const double* x, double* out) const {
  for (const Term& t : terms_)
    if (t.row >= 0) out[t.row] = eval(t, x, nullptr, nullptr);
}

void PathNlp::jac_values(const double* x, double* values) const {
  std::fill(values, values + jac_nnz(), 0.0);
  Eigen::VectorXd gl;
  for (const Term& t : terms_) {
    if (t.row < 0) continue;
    eval(t, x, &gl, nullptr);
    for (std::size_t j = 0; j < t.vars.size(); ++j) values[t.jac_at[j]] += gl[j];
  }
}

void PathNlp::hess_values(const double* x, double sigma, const double* lambda,
                          double* values) const {
  std::fill(values, values + hess_nnz(), 0.0);
  Eigen::MatrixXd hl;
  for (const Term& t : terms_) {
    if (t.kind == Term::linear) continue;
    const double w = t.row < 0 ? sigma : lambda[t.row];
    if (w == 0) continue;
    eval(t, x, nullptr, &hl);
    const int nv = static_cast<int>(t.vars.size());
    int p = 0;
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j <= i; ++j, ++p)
        if (t.hess_at[p] >= 0) values[t.hess_at[p]] += w * hl(i, j);
  }
}

Eigen::VectorXd PathNlp::gradient(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g(n_);
  grad_f(x.data(), g.data());
  return g;
}

Eigen::MatrixXd PathNlp::jacobian(const Eigen::VectorXd& x) const {
  std::vector<double> v(jac_nnz());
  jac_values(x.data(), v.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m_, n_);
  for (int e = 0; e < jac_nnz(); ++e) J(jac_row_[e], jac_col_[e]) += v[e];
  return J;
}

Eigen::MatrixXd PathNlp::hessian(const Eigen::VectorXd& x, double sigma,
                                 const Eigen::VectorXd& lambda) const {
  std::vector<double> v(hess_nnz());
  hess_values(x.data(), sigma, lambda.data(), v.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n_, n_);
  for (int e = 0; e < hess_nnz(); ++e) {
    H(hess_row_[e], hess_col_[e]) += v[e];
    if (hess_row_[e] != hess_col_[e]) H(hess_col_[e], hess_row_[e]) += v[e];
  }
  return H;
}

Eigen::VectorXd PathNlp::fd_gradient(const Eigen::VectorXd& x, double step) const {
  Eigen::VectorXd g(n_), xp = x;
  for (int i = 0; i < n_; ++i) {
    xp[i] = x[i] + step;
    const double fp = f(xp.data());
    xp[i] = x[i] - step;
    const double fm = f(xp.data());
    xp[i] = x[i];
    g[i] = (fp - fm) / (2 * step);
  }
  return g;
}

Eigen::MatrixXd PathNlp::fd_jacobian(const Eigen::VectorXd& x, double step) const {
  Eigen::MatrixXd J(m_, n_);
  Eigen::VectorXd xp = x, gp(m_), gm(m_);
  for (int i = 0; i < n_; ++i) {
    xp[i] = x[i] + step;
    g(xp.data(), gp.data());
    xp[i] = x[i] - step;
    g(xp.data(), gm.data());
    xp[i] = x[i];
    J.col(i) = (gp - gm) / (2 * step);
  }
  return J;
}

Eigen::MatrixXd PathNlp::fd_hessian(const Eigen::VectorXd& x, double sigma,
                                    const Eigen::VectorXd& lambda, double step) const {
  auto grad_lagrangian = [&](const Eigen::VectorXd& at) -> Eigen::VectorXd {
    return sigma * gradient(at) + jacobian(at).transpose() * lambda;
  };
  Eigen::MatrixXd H(n_, n_);
  Eigen::VectorXd xp = x;
  for (int i = 0; i < n_; ++i) {
    xp[i] = x[i] + step;
    const Eigen::VectorXd gp = grad_lagrangian(xp);
    xp[i] = x[i] - step;
    const Eigen::VectorXd gm = grad_lagrangian(xp);
    xp[i] = x[i];
    H.col(i) = (gp - gm) / (2 * step);
  }
  return 0.5 * (H + H.transpose());
}

std::vector<std::vector<Knot>> PathNlp::knots(const double* x) const {
  std::vector<std::vector<Knot>> out;
  for (std::size_t l = 0; l < legs_.size(); ++l) {
    std::vector<Knot> leg(legs_[l].knots);
    for (int k = 0; k < legs_[l].knots; ++k)
      for (int d = 0; d < kDims; ++d) leg[k][d] = x[var(offset_[l] + k, d)];
    out.push_back(std::move(leg));
  }
  return out;
}

}  // namespace tess::planner
