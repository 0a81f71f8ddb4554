// The series palette and the heatmap colour scale (OpenCV's viridis map).
#include "tess/report/color.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "tess/report/grid_plot.hpp"

namespace tess::report {

Color palette(int i) {
  static constexpr std::array<Color, 7> p = {colors::blue,   colors::vermillion, colors::green,
                                             colors::orange, colors::purple,     colors::sky,
                                             colors::yellow};
  const int n = static_cast<int>(p.size());
  return p[((i % n) + n) % n];
}

Color scale_color(double v, double lo, double hi) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
    cv::Mat out;
    cv::applyColorMap(ramp, out, cv::COLORMAP_VIRIDIS);
    return out;
  }();
  double t = (hi > lo) ? (v - lo) / (hi - lo) : 0;
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(t * 255)));
  return Color{c[2], c[1], c[0]};
}

}  // namespace tess::report
