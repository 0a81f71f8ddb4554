// Canvas: OpenCV drawing at 2x with sub-pixel coordinates (shift bits), averaged down with
// INTER_AREA so that solid areas keep their exact colour and edges are anti-aliased.
#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io.hpp"

namespace tess::report::detail {
namespace {

constexpr int kScale = 2;  // supersampling factor
constexpr int kShift = 4;  // sub-pixel bits of OpenCV coordinates
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar bgr(Color c) { return cv::Scalar(c.b, c.g, c.r); }

int stroke(double font, bool bold) {
  // Hershey strokes a little heavier than 1 px for readability at small sizes.
  return std::max(1, static_cast<int>(std::lround(font * kScale * (bold ? 3.8 : 2.5))));
}

}  // namespace

Canvas::Canvas(int width, int height, Color background)
    : width_(width),
      height_(height),
      big_(height * kScale, width * kScale, CV_8UC3, bgr(background)) {}

// Logical pixel centre (i + 0.5) lands between the two supersampled pixels it covers.
cv::Point Canvas::at(P p) const {
  const double f = 1 << kShift;
  return cv::Point(static_cast<int>(std::lround((p.x * kScale - 0.5) * f)),
                   static_cast<int>(std::lround((p.y * kScale - 0.5) * f)));
}

int Canvas::thickness(double width) const {
  return std::max(1, static_cast<int>(std::lround(width * kScale)));
}

void Canvas::line(P a, P b, Color c, double width) {
  cv::line(big_, at(a), at(b), bgr(c), thickness(width), cv::LINE_AA, kShift);
}

void Canvas::polyline(const std::vector<P>& points, Color c, double width, bool dashed) {
  if (points.size() < 2) return;
  if (!dashed) {
    std::vector<cv::Point> pts;
    for (const P& p : points) pts.push_back(at(p));
    cv::polylines(big_, pts, false, bgr(c), thickness(width), cv::LINE_AA, kShift);
    return;
  }
  // Dashes continue their pattern across vertices: on 7 px, off 5 px.
  const double on = 7, off = 5;
  double phase = 0;  // distance into the current on+off period
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const P a = points[i], b = points[i + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double s = 0;
    while (s < len) {
      const bool drawing = phase < on;
      const double step = std::min(len - s, (drawing ? on : on + off) - phase);
      if (drawing) {
        const P p{a.x + (b.x - a.x) * s / len, a.y + (b.y - a.y) * s / len};
        const P q{a.x + (b.x - a.x) * (s + step) / len, a.y + (b.y - a.y) * (s + step) / len};
        line(p, q, c, width);
      }
      s += step;
      phase += step;
      if (phase >= on + off) phase = 0;
    }
  }
}

void Canvas::fill(const std::vector<P>& points, Color c, double alpha) {
  if (points.size() < 3) return;
  std::vector<cv::Point> pts;
  for (const P& p : points) pts.push_back(at(p));
  if (alpha >= 1.0) {
    cv::fillPoly(big_, std::vector<std::vector<cv::Point>>{pts}, bgr(c), cv::LINE_AA, kShift);
    return;
  }
  // Blend through an anti-aliased coverage mask, only over the polygon's bounding box.
  std::vector<cv::Point> whole;
  for (const cv::Point& p : pts) whole.emplace_back(p.x >> kShift, p.y >> kShift);
  const cv::Rect box = cv::boundingRect(whole) + cv::Size(2, 2) - cv::Point(1, 1);
  const cv::Rect roi = box & cv::Rect(0, 0, big_.cols, big_.rows);
  if (roi.empty()) return;
  cv::Mat mask = cv::Mat::zeros(roi.size(), CV_8U);
  const cv::Point offset(-roi.x << kShift, -roi.y << kShift);
  std::vector<cv::Point> local;
  for (const cv::Point& p : pts) local.push_back(p + offset);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{local}, cv::Scalar(255), cv::LINE_AA,
               kShift);
  cv::Mat area = big_(roi);
  const double col[3] = {double(c.b), double(c.g), double(c.r)};
  for (int y = 0; y < roi.height; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    cv::Vec3b* px = area.ptr<cv::Vec3b>(y);
    for (int x = 0; x < roi.width; ++x) {
      if (m[x] == 0) continue;
      const double a = alpha * m[x] / 255.0;
      for (int k = 0; k < 3; ++k)
        px[x][k] = cv::saturate_cast<uchar>(px[x][k] * (1 - a) + col[k] * a);
    }
  }
}

void Canvas::rect(double x0, double y0, double x1, double y1, Color c, double alpha) {
  fill({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, c, alpha);
}

void Canvas::rect_outline(double x0, double y0, double x1, double y1, Color c, double width) {
  polyline({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}}, c, width);
}

void Canvas::marker(P p, Marker shape, double r, Color c, bool hollow) {
  std::vector<P> poly;
  switch (shape) {
    case Marker::circle: {
      const int rr = static_cast<int>(std::lround(r * kScale * (1 << kShift)));
      if (hollow) {
        cv::circle(big_, at(p), rr, bgr(colors::white), -1, cv::LINE_AA, kShift);
        cv::circle(big_, at(p), rr, bgr(c), thickness(1.5), cv::LINE_AA, kShift);
      } else {
        cv::circle(big_, at(p), rr, bgr(c), -1, cv::LINE_AA, kShift);
      }
      return;
    }
    case Marker::square:
      r *= 0.88;
      poly = {{p.x - r, p.y - r}, {p.x + r, p.y - r}, {p.x + r, p.y + r}, {p.x - r, p.y + r}};
      break;
    case Marker::triangle:
      r *= 1.2;
      poly = {{p.x, p.y - r}, {p.x + r * 0.87, p.y + r * 0.5}, {p.x - r * 0.87, p.y + r * 0.5}};
      break;
    case Marker::down_triangle:
      r *= 1.2;
      poly = {{p.x, p.y + r}, {p.x - r * 0.87, p.y - r * 0.5}, {p.x + r * 0.87, p.y - r * 0.5}};
      break;
    case Marker::diamond:
      r *= 1.2;
      poly = {{p.x, p.y - r}, {p.x + r, p.y}, {p.x, p.y + r}, {p.x - r, p.y}};
      break;
  }
  fill(poly, hollow ? colors::white : c);
  if (hollow) {
    poly.push_back(poly.front());
    polyline(poly, c, 1.5);
  }
}

double Canvas::text_width(const std::string& text, double font, bool bold) const {
  int baseline = 0;
  const cv::Size s =
      cv::getTextSize(ascii(text), kFont, font * kScale, stroke(font, bold), &baseline);
  return double(s.width) / kScale;
}

double Canvas::fit(const std::string& text, double font, double max_width, bool bold) const {
  while (font > 0.3 && text_width(text, font, bold) > max_width) font -= 0.02;
  return font;
}

double Canvas::text_height(double font) const {
  int baseline = 0;
  return double(cv::getTextSize("H", kFont, font * kScale, stroke(font, false), &baseline).height) /
         kScale;
}

void Canvas::text(const std::string& text, P p, double font, Color c, Align align, VAlign valign,
                  bool bold) {
  const std::string s = ascii(text);
  const double w = text_width(s, font, bold), h = text_height(font);
  double x = p.x, y = p.y;
  if (align == Align::center) x -= w / 2;
  if (align == Align::right) x -= w;
  if (valign == VAlign::top) y += h;
  if (valign == VAlign::middle) y += h / 2;
  const cv::Point org(static_cast<int>(std::lround(x * kScale)),
                      static_cast<int>(std::lround(y * kScale)));
  cv::putText(big_, s, org, kFont, font * kScale, bgr(c), stroke(font, bold), cv::LINE_AA);
}

void Canvas::vertical_text(const std::string& text, P p, double font, Color c) {
  const std::string s = ascii(text);
  int baseline = 0;
  const int th = stroke(font, false);
  const cv::Size size = cv::getTextSize(s, kFont, font * kScale, th, &baseline);
  const int pad = 2 * th;
  cv::Mat strip(size.height + baseline + 2 * pad, size.width + 2 * pad, CV_8UC3,
                cv::Scalar(255, 255, 255));
  cv::putText(strip, s, cv::Point(pad, pad + size.height), kFont, font * kScale, bgr(c), th,
              cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  // Centre the glyphs (not the descender room) on p.
  const int cx = static_cast<int>(std::lround(p.x * kScale)) - (pad + size.height / 2);
  const int cy = static_cast<int>(std::lround(p.y * kScale)) - turned.rows / 2;
  const cv::Rect dst =
      cv::Rect(cx, cy, turned.cols, turned.rows) & cv::Rect(0, 0, big_.cols, big_.rows);
  if (dst.empty()) return;
  cv::Mat area = big_(dst);
  cv::min(area, turned(cv::Rect(dst.x - cx, dst.y - cy, dst.width, dst.height)), area);
}

cv::Mat Canvas::image() const {
  cv::Mat out;
  cv::resize(big_, out, cv::Size(width_, height_), 0, 0, cv::INTER_AREA);
  return out;
}

std::vector<unsigned char> Canvas::png() const {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", image(), bytes, {cv::IMWRITE_PNG_COMPRESSION, 6});
  return bytes;
}

void Canvas::save_png(const std::string& path) const {
  const std::vector<unsigned char> bytes = png();
  write_file_atomic(path, std::string(bytes.begin(), bytes.end()));
}

std::string ascii(const std::string& text) {
  static const std::pair<const char*, const char*> spelled[] = {
      {"\xC3\x97", "x"},      {"\xE2\x80\x93", "-"},  {"\xE2\x80\x94", "-"},
      {"\xC2\xB1", "+/-"},    {"\xC2\xB0", " deg"},   {"\xE2\x80\x99", "'"},
      {"\xE2\x80\x9C", "\""}, {"\xE2\x80\x9D", "\""}, {"\xE2\x86\x92", "->"},
      {"\xE2\x89\xA4", "<="}, {"\xE2\x89\xA5", ">="}};
  std::string out;
  for (size_t i = 0; i < text.size();) {
    const unsigned char ch = static_cast<unsigned char>(text[i]);
    if (ch < 0x80) {
      out += (ch < 0x20) ? ' ' : char(ch);
      ++i;
      continue;
    }
    bool found = false;
    for (const auto& [from, to] : spelled) {
      const std::string f = from;
      if (text.compare(i, f.size(), f) == 0) {
        out += to;
        i += f.size();
        found = true;
        break;
      }
    }
    if (found) continue;
    // One '?' per unknown UTF-8 character: skip its continuation bytes.
    out += '?';
    ++i;
    while (i < text.size() && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80) ++i;
  }
  return out;
}

}  // namespace tess::report::detail
