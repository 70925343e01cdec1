// MeasureGradients: the image gradient at each segment's middle, from a 3x3
// Sobel stencil evaluated only at a few pixels (no full-image filtering).
#include <algorithm>
#include <cmath>

#include "core/features/detector.h"

namespace ulysse {
namespace {

// Sobel at (x, y), border replicated. Returns (gx, gy) in Sobel units.
inline void SobelAt(const cv::Mat& gray, int x, int y, double* gx, double* gy) {
  const int x0 = std::max(x - 1, 0), x2 = std::min(x + 1, gray.cols - 1);
  const int y0 = std::max(y - 1, 0), y2 = std::min(y + 1, gray.rows - 1);
  const uchar* r0 = gray.ptr<uchar>(y0);
  const uchar* r1 = gray.ptr<uchar>(y);
  const uchar* r2 = gray.ptr<uchar>(y2);
  *gx = (r0[x2] + 2.0 * r1[x2] + r2[x2]) - (r0[x0] + 2.0 * r1[x0] + r2[x0]);
  *gy = (r2[x0] + 2.0 * r2[x] + r2[x2]) - (r0[x0] + 2.0 * r0[x] + r0[x2]);
}

}  // namespace

void MeasureGradients(const cv::Mat& gray, std::vector<Segment>* segments) {
  if (gray.empty() || gray.type() != CV_8UC1) {
    for (auto& s : *segments) s.gradient_angle = s.gradient_magnitude = 0;
    return;
  }
  // Sobel of a ramp of slope 1 gray level/pixel is 8: divide to get gray levels per pixel.
  constexpr double kSobelToPerPixel = 1.0 / 8.0;
  // Samples along the segment around its middle; across it, the strongest of
  // three pixels, so a line a pixel off the edge's gradient peak still measures it.
  constexpr int kAlong = 2;  // samples at -2..2 px (clamped to the segment)
  for (auto& s : *segments) {
    const Vector2 mid = 0.5 * (s.p1 + s.p2);
    const Vector2 d = s.direction;
    const Vector2 n(-d.y(), d.x());
    const double half = 0.5 * s.length;
    double sum_x = 0, sum_y = 0;
    int count = 0;
    for (int a = -kAlong; a <= kAlong; ++a) {
      const double t = std::clamp(static_cast<double>(a), -half, half);
      double best_x = 0, best_y = 0, best_m2 = -1;
      for (int c = -1; c <= 1; ++c) {
        const Vector2 q = mid + t * d + c * n;
        const int x = static_cast<int>(std::lround(q.x())), y = static_cast<int>(std::lround(q.y()));
        if (x < 0 || y < 0 || x >= gray.cols || y >= gray.rows) continue;
        double gx, gy;
        SobelAt(gray, x, y, &gx, &gy);
        const double m2 = gx * gx + gy * gy;
        if (m2 > best_m2) best_m2 = m2, best_x = gx, best_y = gy;
      }
      if (best_m2 < 0) continue;
      // Orient the samples alike before summing (texture can flip a weak one).
      if (count > 0 && best_x * sum_x + best_y * sum_y < 0) continue;
      sum_x += best_x, sum_y += best_y, ++count;
    }
    if (count == 0) {
      s.gradient_angle = s.gradient_magnitude = 0;
      continue;
    }
    const double gx = sum_x / count * kSobelToPerPixel, gy = sum_y / count * kSobelToPerPixel;
    s.gradient_angle = std::atan2(gy, gx);
    s.gradient_magnitude = std::hypot(gx, gy);
  }
}

}  // namespace ulysse
