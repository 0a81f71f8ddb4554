// Test helpers: a scratch folder per test, PNGs read back with OpenCV, colour lookups.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "tess/report/axes.hpp"
#include "tess/report/color.hpp"

namespace tess::report::test {

// A fresh folder under the system temp dir, named after the running test.
inline std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("tess_report_" + std::string(info->test_suite_name()) + "_" + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A frame for percentages: y fixed to [0, 100].
inline Frame percent_frame() {
  Frame f;
  f.y_min = 0;
  f.y_max = 100;
  return f;
}

inline cv::Mat read_png(const std::filesystem::path& path) {
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(img.empty()) << "cannot read " << path;
  return img;
}

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline Color pixel(const cv::Mat& img, double x, double y) {
  const cv::Vec3b v =
      img.at<cv::Vec3b>(static_cast<int>(std::floor(y)), static_cast<int>(std::floor(x)));
  return Color{v[2], v[1], v[0]};
}

inline bool near(Color a, Color b, int tol = 10) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

// Whether colour c appears within `radius` pixels of (x, y).
inline bool color_near(const cv::Mat& img, double x, double y, Color c, int radius = 1,
                       int tol = 10) {
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      const double xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= img.cols || yy >= img.rows) continue;
      if (near(pixel(img, xx, yy), c, tol)) return true;
    }
  }
  return false;
}

inline std::string str(Color c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "(%d,%d,%d)", c.r, c.g, c.b);
  return buf;
}

// Runs f and returns the std::invalid_argument message it threw ("" when it did not throw).
template <class F>
std::string invalid_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace tess::report::test
