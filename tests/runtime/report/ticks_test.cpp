// nice_ticks and tick_label: round steps covering the range, labels with just enough decimals.
#include <gtest/gtest.h>

#include <cmath>

#include "tess/report/axes.hpp"

namespace tess::report {
namespace {

TEST(Ticks, RoundStepsCoverTheRange) {
  EXPECT_EQ(nice_ticks(0, 100), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(nice_ticks(0.3, 2.9), (std::vector<double>{0, 1, 2, 3}));
  const std::vector<double> t = nice_ticks(0, 1);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_NEAR(t[3], 0.6, 1e-12);
  EXPECT_EQ(nice_ticks(0, 3, 6, true), (std::vector<double>{0, 1, 2, 3}));
  EXPECT_EQ(nice_ticks(0, 10, 6, false), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(0, 12, 6, false), (std::vector<double>{0, 2.5, 5, 7.5, 10, 12.5}));
  EXPECT_EQ(nice_ticks(0, 12, 6, true), (std::vector<double>{0, 5, 10, 15}));
  // A single value gets a range around it.
  const std::vector<double> one = nice_ticks(50, 50);
  EXPECT_LT(one.front(), 50);
  EXPECT_GT(one.back(), 50);
  EXPECT_THROW(nice_ticks(NAN, 1), std::invalid_argument);
}

TEST(Ticks, LabelsUseTheStepsDecimals) {
  EXPECT_EQ(tick_label(20, 20), "20");
  EXPECT_EQ(tick_label(0.5, 0.5), "0.5");
  EXPECT_EQ(tick_label(7.5, 2.5), "7.5");
  EXPECT_EQ(tick_label(0.6000000000000001, 0.2), "0.6");
  EXPECT_EQ(tick_label(-0.0, 1), "0");
  EXPECT_EQ(tick_label(0.05, 0.05), "0.05");
}

}  // namespace
}  // namespace tess::report
