// Analytic objective gradient, constraint Jacobian and Lagrangian Hessian against their
// finite-difference twins at random points, for each stage kind; Ipopt's derivative checker
// agrees; the clearance superellipsoid contains its keep-out box.
#include "tess/planner/path_nlp.hpp"

#include <gtest/gtest.h>

#include "helpers.hpp"
#include "tess/sim/rng.hpp"

namespace tess::planner {
namespace {

// Largest absolute difference relative to the larger entry magnitude (at least 1).
double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double scale = std::max({1.0, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

// A random point near the initial path with every clearance value finite.
Eigen::VectorXd random_point(const PathNlp& nlp, sim::Rng& rng) {
  const std::vector<double> x0 = nlp.initial();
  Eigen::VectorXd x(nlp.n());
  for (int i = 0; i < nlp.n(); ++i) x[i] = x0[i] + rng.uniform(-0.01, 0.01);
  return x;
}

class Derivatives : public ::testing::TestWithParam<sim::StageKind> {};

TEST_P(Derivatives, MatchFiniteDifferences) {
  const test::StageCase c = test::stage_case(GetParam(), 3);
  sim::Rng rng(11);
  const StageProblem pb = stage_problem(sim::default_scene(), c.stage, c.obs, {}, rng);
  const PathNlp nlp(pb.legs, pb.limits);
  ASSERT_GT(nlp.m(), 0);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd x = random_point(nlp, rng);
    Eigen::VectorXd lambda(nlp.m());
    for (int i = 0; i < nlp.m(); ++i) lambda[i] = rng.uniform(-1, 1);
    const double sigma = rng.uniform(0.5, 2);
    EXPECT_LT(relative_error(nlp.gradient(x), nlp.fd_gradient(x)), 1e-6)
        << test::kind_name(GetParam());
    EXPECT_LT(relative_error(nlp.jacobian(x), nlp.fd_jacobian(x)), 1e-6)
        << test::kind_name(GetParam());
    EXPECT_LT(relative_error(nlp.hessian(x, sigma, lambda), nlp.fd_hessian(x, sigma, lambda)), 1e-5)
        << test::kind_name(GetParam());
  }
}

TEST_P(Derivatives, IpoptsCheckerFindsNoError) {
  const test::StageCase c = test::stage_case(GetParam(), 4);
  sim::Rng rng(12);
  // Few knots: Ipopt 3.11's checker itself costs time quadratic in the variables.
  PlannerSettings few;
  few.knots = 14;
  const StageProblem pb = stage_problem(sim::default_scene(), c.stage, c.obs, few, rng);
  SolveOptions opt;
  opt.derivative_test = true;
  const SolveResult r = solve(PathNlp(pb.legs, pb.limits), opt);
  EXPECT_EQ(r.derivative_errors, 0) << r.derivative_report;
  EXPECT_TRUE(r.ok()) << status_name(r.status);
}

INSTANTIATE_TEST_SUITE_P(Kinds, Derivatives,
                         ::testing::Values(sim::StageKind::pick, sim::StageKind::place,
                                           sim::StageKind::press),
                         [](const auto& info) { return std::string(test::kind_name(info.param)); });

// A wrong Hessian entry is what the twins exist to catch: perturbing a clearance obstacle's
// size between the analytic and the finite-difference problem shows up.
TEST(Derivatives, TwinsTellDifferentProblemsApart) {
  const test::StageCase c = test::stage_case(sim::StageKind::place, 3);
  sim::Rng rng(13);
  StageProblem pb = stage_problem(sim::default_scene(), c.stage, c.obs, {}, rng);
  ASSERT_FALSE(pb.legs[0].obstacles.empty());
  const PathNlp nlp(pb.legs, pb.limits);
  pb.legs[0].obstacles[0].a *= 1.01;
  const PathNlp other(pb.legs, pb.limits);
  const Eigen::VectorXd x = random_point(nlp, rng);
  EXPECT_GT(relative_error(nlp.jacobian(x), other.fd_jacobian(x)), 1e-6);
}

TEST(Clearance, SuperellipsoidContainsTheKeepOut) {
  sim::Rng rng(5);
  const Assembly as{0.03, 0.04};
  for (bool round : {true, false}) {
    const Keepout k{round, 0.1, -0.2, 0.3, 0.07, 0.05, 0.09};
    const Obstacle o = enclose(k, as);
    for (int i = 0; i < 2000; ++i) {
      const std::array<double, 3> p{k.cx + rng.uniform(-0.2, 0.2), k.cy + rng.uniform(-0.2, 0.2),
                                    as.low + rng.uniform(0, 0.15)};
      if (!outside(k, as, p)) {
        EXPECT_LT(clearance(o, p), 0) << round << " " << p[0] << " " << p[1];
      }
    }
    // Far away and high above are clear.
    EXPECT_GT(clearance(o, {k.cx + 0.3, k.cy, as.low}), 0);
    EXPECT_GT(clearance(o, {k.cx, k.cy, as.low + 0.2}), 0);
  }
}

}  // namespace
}  // namespace tess::planner
