#include "core/features/segment_coverage.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace ulysse {

double CoveredFraction(const Vector2& a, const Vector2& b, const std::vector<Segment>& segments,
                       const CoverageOptions& options) {
  const double len = (b - a).norm();
  if (!(len > 0)) return 0;
  const Vector2 d = (b - a) / len;
  const double cos_max = std::cos(Deg2Rad(options.max_angle_deg));
  std::vector<std::pair<double, double>> spans;
  for (const auto& s : segments) {
    if (!(s.length > 0) || std::abs(s.direction.dot(d)) < cos_max) continue;
    const Vector2 n(-s.direction.y(), s.direction.x());
    if (std::abs(n.dot(a - s.p1)) > options.max_distance_px ||
        std::abs(n.dot(b - s.p1)) > options.max_distance_px) {
      continue;
    }
    double t1 = d.dot(s.p1 - a), t2 = d.dot(s.p2 - a);
    if (t1 > t2) std::swap(t1, t2);
    t1 = std::max(t1, 0.0), t2 = std::min(t2, len);
    if (t2 > t1) spans.emplace_back(t1, t2);
  }
  std::sort(spans.begin(), spans.end());
  double covered = 0, end = 0;
  for (const auto& [t1, t2] : spans) {
    const double from = std::max(t1, end);
    if (t2 > from) covered += t2 - from;
    end = std::max(end, t2);
  }
  return covered / len;
}

}  // namespace ulysse
