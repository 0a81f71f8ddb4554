// The internal canvas: solid fills keep their exact colour through the 2x averaging, alpha
// fills blend, dashes leave gaps, vertical text only darkens, and labels become ASCII.
#include "canvas.hpp"

#include <gtest/gtest.h>

#include "image_check.hpp"

namespace tess::report::detail {
namespace {

Color at(const cv::Mat& img, int x, int y) { return test::pixel(img, x, y); }

TEST(Canvas, SolidAndBlendedFills) {
  Canvas cv(200, 150);
  cv.rect(10, 10, 50, 50, colors::blue);
  cv.rect(60, 10, 100, 50, Color{0, 0, 0}, 0.5);
  const cv::Mat img = cv.image();
  EXPECT_EQ(img.cols, 200);
  EXPECT_EQ(img.rows, 150);
  EXPECT_TRUE(test::near(at(img, 10, 10), colors::blue, 0));
  EXPECT_TRUE(test::near(at(img, 49, 49), colors::blue, 0));
  EXPECT_TRUE(test::near(at(img, 51, 30), colors::white, 0));
  EXPECT_TRUE(test::near(at(img, 80, 30), Color{128, 128, 128}, 1));
}

TEST(Canvas, DashedLinesHaveGaps) {
  Canvas cv(200, 150);
  cv.polyline({{10, 75.5}, {190, 75.5}}, colors::vermillion, 2, true);
  const cv::Mat img = cv.image();
  // A 12 px period (7 on, 5 off, round caps shorten the gaps): about 15 dashes over 176 px.
  int dashes = 0;
  bool was = false;
  for (int x = 12; x < 188; ++x) {
    const bool ink = test::near(at(img, x, 75), colors::vermillion, 20);
    if (ink && !was) ++dashes;
    was = ink;
  }
  EXPECT_GE(dashes, 13);
  EXPECT_LE(dashes, 16);
}

TEST(Canvas, VerticalTextDarkensOnly) {
  Canvas cv(200, 150);
  cv.rect(0, 0, 200, 150, colors::grid);
  cv.vertical_text("success (%)", {100, 75}, kLabelFont, colors::text);
  const cv::Mat img = cv.image();
  int dark = 0;
  for (int y = 0; y < 150; ++y) {
    for (int x = 0; x < 200; ++x) {
      const Color c = at(img, x, y);
      EXPECT_LE(c.r, colors::grid.r);
      if (c.r < 120) {
        ++dark;
        EXPECT_NEAR(x, 100, 10) << "glyph pixel far from the text's column";
      }
    }
  }
  EXPECT_GT(dark, 50);
}

TEST(Canvas, LabelsBecomeAscii) {
  EXPECT_EQ(ascii("object \xC3\x97 receptacle"), "object x receptacle");
  EXPECT_EQ(ascii("78 \xC2\xB1 2"), "78 +/- 2");
  EXPECT_EQ(ascii("a\tb"), "a b");
  EXPECT_EQ(ascii("\xE6\x97\xA5!"), "?!");
}

}  // namespace
}  // namespace tess::report::detail
