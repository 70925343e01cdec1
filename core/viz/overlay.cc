#include "core/viz/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "core/scene/visibility.h"

namespace ulysse {

cv::Mat ToBgr(const cv::Mat& image, cv::Size size) {
  cv::Mat out;
  if (image.empty()) {
    out = cv::Mat::zeros(size, CV_8UC3);
  } else if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  } else {
    out = image.clone();
  }
  return out;
}

namespace {
// cv::line takes fixed-point coordinates for sub-pixel drawing.
constexpr int kShift = 4;
cv::Point Fixed(const Vector2& p) {
  return cv::Point(int(std::lround(p.x() * (1 << kShift))), int(std::lround(p.y() * (1 << kShift))));
}
}  // namespace

void DrawIdealLine(cv::Mat* canvas, const Camera& camera, const Vector2& a, const Vector2& b,
                   const cv::Scalar& color, int thickness) {
  const int samples = camera.HasDistortion() ? 16 : 1;
  Vector2 prev = camera.Distort(a);
  for (int i = 1; i <= samples; ++i) {
    const Vector2 next = camera.Distort(a + (b - a) * (double(i) / samples));
    cv::line(*canvas, Fixed(prev), Fixed(next), color, thickness, cv::LINE_AA, kShift);
    prev = next;
  }
}

void DrawModel(cv::Mat* canvas, const SiteModel& model, const Camera& camera,
               const Rigid3& cam_from_world, const cv::Scalar& color, int thickness) {
  for (const VisibleEdge& e : VisibleEdges(model, camera, cam_from_world)) {
    DrawIdealLine(canvas, camera, e.p1, e.p2, color, thickness);
  }
}

void DrawImageSegments(cv::Mat* canvas, const std::vector<Segment>& segments,
                       const cv::Scalar& color, int thickness) {
  for (const Segment& s : segments) {
    cv::line(*canvas, Fixed(s.p1), Fixed(s.p2), color, thickness, cv::LINE_AA, kShift);
  }
}

void DrawIdealSegments(cv::Mat* canvas, const Camera& camera, const std::vector<Segment>& segments,
                       const cv::Scalar& color, int thickness) {
  for (const Segment& s : segments) DrawIdealLine(canvas, camera, s.p1, s.p2, color, thickness);
}

void DrawTextLines(cv::Mat* canvas, const std::vector<std::string>& lines) {
  if (lines.empty()) return;
  const double scale = 0.45;
  const int line_height = 17;
  int width = 0;
  for (const std::string& l : lines) {
    int baseline = 0;
    width = std::max(width, cv::getTextSize(l, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width);
  }
  const cv::Rect band(0, 0, std::min(canvas->cols, width + 12),
                      std::min(canvas->rows, int(lines.size()) * line_height + 8));
  cv::Mat roi = (*canvas)(band);
  roi *= 0.35;  // darken behind the text
  for (size_t i = 0; i < lines.size(); ++i) {
    cv::putText(*canvas, lines[i], cv::Point(6, 16 + int(i) * line_height), cv::FONT_HERSHEY_SIMPLEX,
                scale, colors::kText, 1, cv::LINE_AA);
  }
}

std::string AttitudeText(const Attitude& a) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "Rx %.2f  Ry %.2f  Rz %.2f deg   Tx %.3f  Ty %.3f  Tz %.3f m",
                a.rx_deg, a.ry_deg, a.rz_deg, a.tx, a.ty, a.tz);
  return buf;
}

}  // namespace ulysse
