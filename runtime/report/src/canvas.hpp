// Drawing surface of every plot: OpenCV primitives in logical pixel coordinates, rendered at
// twice the size and averaged down, so lines and Hershey text come out smooth.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tess/report/color.hpp"

namespace tess::report::detail {

struct P {
  double x = 0, y = 0;
};

enum class Align { left, center, right };
enum class VAlign { top, middle, baseline };
enum class Marker { circle, square, triangle, diamond, down_triangle };

// Text sizes (OpenCV font scales at the final size).
inline constexpr double kTickFont = 0.42, kLabelFont = 0.48, kTitleFont = 0.62;

class Canvas {
 public:
  Canvas(int width, int height, Color background = colors::white);
  int width() const { return width_; }
  int height() const { return height_; }

  void line(P a, P b, Color c, double width);
  void polyline(const std::vector<P>& points, Color c, double width, bool dashed = false);
  // Filled polygon, blended with opacity alpha over what is already drawn.
  void fill(const std::vector<P>& points, Color c, double alpha = 1.0);
  void rect(double x0, double y0, double x1, double y1, Color c, double alpha = 1.0);
  void rect_outline(double x0, double y0, double x1, double y1, Color c, double width);
  void marker(P at, Marker shape, double radius, Color c, bool hollow);

  double text_width(const std::string& text, double font, bool bold = false) const;
  double text_height(double font) const;  // cap height
  // The font, made smaller (down to 0.3) until text fits in max_width.
  double fit(const std::string& text, double font, double max_width, bool bold = false) const;
  void text(const std::string& text, P at, double font, Color c, Align align = Align::left,
            VAlign valign = VAlign::baseline, bool bold = false);
  // Text turned a quarter counter-clockwise (reading upward), centred on `at`; drawn darkening
  // only, so it belongs on a light background.
  void vertical_text(const std::string& text, P at, double font, Color c);

  // The final image (width x height, BGR) and its PNG encoding.
  cv::Mat image() const;
  std::vector<unsigned char> png() const;
  void save_png(const std::string& path) const;

 private:
  cv::Point at(P p) const;
  int thickness(double width) const;
  int width_, height_;
  cv::Mat big_;  // 2x supersampled
};

// Plain ASCII for the Hershey fonts: a few common symbols are spelled out, others become '?'.
std::string ascii(const std::string& text);

}  // namespace tess::report::detail
