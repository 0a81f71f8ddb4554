// The Eigen include: dense algebra and geometry both come through it.
#include "tess/base/eigen.hpp"

#include <gtest/gtest.h>

namespace tess::base {
namespace {

TEST(EigenInclude, GivesDenseAndGeometry) {
  const Eigen::Matrix3d m = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR((m.transpose() * m - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(Eigen::Quaterniond(m).angularDistance(Eigen::Quaterniond::Identity()), 0.5, 1e-12);
}

}  // namespace
}  // namespace tess::base
