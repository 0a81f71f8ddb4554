// RGB images as the BGR matrices OpenCV writes.
#pragma once
#include <opencv2/imgproc.hpp>

#include "tess/sim/observation.hpp"

namespace tess::sim {

inline cv::Mat to_bgr(const Image& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

}  // namespace tess::sim
