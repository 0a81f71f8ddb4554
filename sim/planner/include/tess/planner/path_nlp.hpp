// One stage's trajectory optimisation as plain math: knots (x, y, z, yaw) on legs between fixed
// waypoints, minimum acceleration, speed / acceleration / yaw-rate limits and obstacle clearance,
// with analytic derivatives and their finite-difference twins. Ipopt sees it through solve.hpp.
#pragma once
#include <array>
#include <vector>

#include "tess/base/eigen.hpp"

namespace tess::planner {

// Legend: N knots over all legs, n = 4 N variables (x, y, z, yaw per knot), m constraints.
inline constexpr int kDims = 4;
using Knot = std::array<double, kDims>;

// Space an obstacle keeps free, as the superellipsoid level f = (h)^8 + (zl / top)^8 >= 1 where
// h is rho / a for a round obstacle or the box's (u / a, v / b) and zl = z - low is the height
// of the carried assembly's lowest point. Sizes are already grown by clearance and the
// assembly's radius and inflated so that the superellipsoid contains the box (see geometry.hpp).
struct Obstacle {
  bool round = true;
  double cx = 0, cy = 0, yaw = 0;  // centre (m) and turn about z (box only, rad)
  double a = 0, b = 0;             // round: radius a; box: half-widths along its x and y (m)
  double top = 0;                  // m above the table
  double low = 0;                  // m from the eef down to the assembly's lowest point
};

// log f and its derivatives with respect to the eef position p.
double clearance(const Obstacle& o, const std::array<double, 3>& p);
void clearance_derivatives(const Obstacle& o, const std::array<double, 3>& p, double& value,
                           Eigen::Vector3d& grad, Eigen::Matrix3d& hess);

// A rest-to-rest piece of path: knots 0 and knots-1 are fixed, knots from corridor_from on lie in
// the corridor box (a vertical descent or ascent), the knots between are free within the
// workspace box and keep clear of the obstacles.
struct Leg {
  int knots = 0;  // >= 3
  double dt = 0;  // s between knots
  Knot start{}, end{};
  int corridor_from = 0;
  Knot corridor_lo{}, corridor_hi{};
  Knot via_lo{}, via_hi{};  // the box of knot corridor_from itself (where the corridor starts)
  Knot lo{}, hi{};
  std::vector<Obstacle> obstacles;
  std::vector<Knot> guess;  // initial knots, empty: straight lines
};

struct Limits {
  double max_speed = 0.25;    // m/s
  double max_accel = 1.5;     // m/s^2
  double max_yaw_rate = 1.5;  // rad/s
  double yaw_weight = 0.05;   // objective weight of yaw acceleration against position (m/rad)^2
};

class PathNlp {
 public:
  PathNlp(std::vector<Leg> legs, const Limits& limits);

  int n() const { return n_; }
  int m() const { return m_; }
  const std::vector<Leg>& legs() const { return legs_; }
  int knot_offset(int leg) const { return offset_[leg]; }  // first knot of a leg
  void bounds(double* x_lo, double* x_hi, double* g_lo, double* g_hi) const;
  std::vector<double> initial() const;

  double f(const double* x) const;
  void grad_f(const double* x, double* grad) const;
  void g(const double* x, double* out) const;
  // Jacobian and lower-triangle Hessian of the Lagrangian in triplet form.
  int jac_nnz() const { return static_cast<int>(jac_row_.size()); }
  int hess_nnz() const { return static_cast<int>(hess_row_.size()); }
  const std::vector<int>& jac_rows() const { return jac_row_; }
  const std::vector<int>& jac_cols() const { return jac_col_; }
  const std::vector<int>& hess_rows() const { return hess_row_; }
  const std::vector<int>& hess_cols() const { return hess_col_; }
  void jac_values(const double* x, double* values) const;
  void hess_values(const double* x, double sigma, const double* lambda, double* values) const;

  // Dense forms of the analytic derivatives (m x n, full symmetric n x n) and their central
  // finite-difference twins: gradient and Jacobian from f and g, the Hessian from the gradient
  // of the Lagrangian.
  Eigen::VectorXd gradient(const Eigen::VectorXd& x) const;
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& x) const;
  Eigen::MatrixXd hessian(const Eigen::VectorXd& x, double sigma,
                          const Eigen::VectorXd& lambda) const;
  Eigen::VectorXd fd_gradient(const Eigen::VectorXd& x, double step = 1e-6) const;
  Eigen::MatrixXd fd_jacobian(const Eigen::VectorXd& x, double step = 1e-6) const;
  Eigen::MatrixXd fd_hessian(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda,
                             double step = 1e-6) const;

  // The solution's knots per leg.
  std::vector<std::vector<Knot>> knots(const double* x) const;

 private:
  // One smooth piece of f or of a constraint row over a few variables.
  struct Term {
    enum Kind { squares, linear, clear } kind = squares;
    int row = -1;           // constraint row, -1 for the objective
    std::vector<int> vars;  // global variable indices
    // squares: value = scale * sum over dims of (sum_j coef_j * x)^2, vars grouped by dim;
    // linear: value = sum_j coef_j * x_j.
    std::vector<double> coef;
    int dims = 1;
    double scale = 1;
    Obstacle obstacle;         // clear: log f of knot (vars = x, y, z)
    std::vector<int> jac_at;   // per var: its Jacobian entry
    std::vector<int> hess_at;  // per local lower pair (i >= j): Hessian entry or -1
  };
  void add_terms();
  void add_squares(int row, const std::vector<int>& knot, const std::vector<double>& coef, int dim0,
                   int dims, double scale);
  void index_derivatives();
  // Local value, gradient and Hessian of a term.
  double eval(const Term& t, const double* x, Eigen::VectorXd* grad, Eigen::MatrixXd* hess) const;
  int var(int knot, int dim) const { return kDims * knot + dim; }

  std::vector<Leg> legs_;
  Limits limits_;
  std::vector<int> offset_;
  int n_ = 0, m_ = 0;
  std::vector<Term> terms_;
  std::vector<double> g_lo_, g_hi_;
  std::vector<int> jac_row_, jac_col_, hess_row_, hess_col_;
};

}  // namespace tess::planner
