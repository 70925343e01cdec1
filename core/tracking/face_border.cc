#include "core/tracking/face_border.h"

#include <algorithm>
#include <cmath>

#include "core/tracking/m3_matching.h"

namespace ulysse {
namespace {

double Cross(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether a and b run parallel within max_angle_deg, overlap over
// min_overlap_fraction of the shorter and lie min_gap_px..max_gap_px apart
// (the shorter's middle from the longer's line); *gap when so.
bool ParallelAndClose(const Segment& a, const Segment& b, const FaceBorderOptions& o, double* gap) {
  const double la = (a.p2 - a.p1).norm(), lb = (b.p2 - b.p1).norm();
  const Segment& longer = la >= lb ? a : b;
  const Segment& shorter = la >= lb ? b : a;
  const double long_length = std::max(la, lb), short_length = std::min(la, lb);
  if (long_length < 1e-9) return false;
  const Vector2 u = (longer.p2 - longer.p1) / long_length;
  *gap = std::abs(Cross(u, 0.5 * (shorter.p1 + shorter.p2) - longer.p1));
  if (!(*gap >= o.min_gap_px && *gap <= o.max_gap_px)) return false;
  if (LineAngleDeg(a.p1, a.p2, b.p1, b.p2) > o.max_angle_deg) return false;
  return CoveredLength(longer.p1, longer.p2, shorter.p1, shorter.p2) >= o.min_overlap_fraction * short_length;
}

}  // namespace

bool RunsBeyond(const VisibleEdge& edge, const Segment& inner, const Segment& outer, const FaceBorderOptions& o) {
  if (!o.enabled || edge.face_side == 0) return false;
  const Vector2 along = edge.p2 - edge.p1;
  const double length = along.norm();
  if (length < 1e-9) return false;
  const Vector2 u = along / length;
  // Signed offsets across the edge, positive away from the faces.
  const double away = -edge.face_side;
  auto offset = [&](const Vector2& q) { return away * Cross(u, q - edge.p1); };
  const double gap = 0.5 * (offset(outer.p1) + offset(outer.p2)) - 0.5 * (offset(inner.p1) + offset(inner.p2));
  if (gap < o.min_gap_px || gap > o.max_gap_px) return false;
  if (LineAngleDeg(inner.p1, inner.p2, outer.p1, outer.p2) > o.max_angle_deg) return false;
  const double covered = CoveredLength(inner.p1, inner.p2, outer.p1, outer.p2);
  const double shorter = std::min((inner.p2 - inner.p1).norm(), (outer.p2 - outer.p1).norm());
  return covered >= o.min_overlap_fraction * shorter;
}

void MarkLinesInsideFace(const VisibleEdge& edge, const std::vector<Segment>& segments, const FaceBorderOptions& o,
                         const std::vector<int>& c, const std::vector<char>& may_be_outer,
                         std::vector<char>* inside) {
  inside->assign(c.size(), 0);
  if (!o.enabled || edge.face_side == 0 || c.size() < 2) return;
  for (size_t i = 0; i < c.size(); ++i) {
    for (size_t j = 0; j < c.size() && !(*inside)[i]; ++j) {
      if (i != j && may_be_outer[j] && RunsBeyond(edge, segments[c[i]], segments[c[j]], o)) (*inside)[i] = 1;
    }
  }
}

bool OnFaceSide(const VisibleEdge& edge, const Segment& line, const Segment& other) {
  if (edge.face_side == 0) return edge.crease;
  const Vector2 along = edge.p2 - edge.p1;
  const double side = Cross(along, 0.5 * (other.p1 + other.p2) - 0.5 * (line.p1 + line.p2));
  return side * edge.face_side > 0;
}

bool OppositePolarity(const Segment& a, const Segment& b) {
  if (!(a.gradient_magnitude > 0) || !(b.gradient_magnitude > 0)) return false;
  return std::cos(a.gradient_angle - b.gradient_angle) < 0;
}

std::vector<int> FindBandPartners(const std::vector<Segment>& segments, const FaceBorderOptions& o) {
  const int n = static_cast<int>(segments.size());
  if (!o.enabled || !o.refuse_bands) return {};
  // Sorted by line direction (mod pi), so that only nearly parallel pairs are tried.
  std::vector<std::pair<double, int>> by_angle(n);
  for (int i = 0; i < n; ++i) {
    const Vector2 d = segments[i].p2 - segments[i].p1;
    double a = std::atan2(d.y(), d.x());
    if (a < 0) a += M_PI;
    if (a >= M_PI) a -= M_PI;
    by_angle[i] = {a, i};
  }
  std::sort(by_angle.begin(), by_angle.end());
  // Bounding boxes grown by the widest band: most parallel pairs lie apart.
  std::vector<Vector2> lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    lo[i] = segments[i].p1.cwiseMin(segments[i].p2).array() - o.max_gap_px;
    hi[i] = segments[i].p1.cwiseMax(segments[i].p2).array() + o.max_gap_px;
  }
  const double max_angle = o.max_angle_deg * M_PI / 180;
  std::vector<int> nearest(n, -1);
  std::vector<double> nearest_gap(n, 0);
  auto consider = [&](int i, int j) {
    if ((lo[i].array() > hi[j].array()).any() || (lo[j].array() > hi[i].array()).any()) return;
    const Segment& a = segments[i];
    const Segment& b = segments[j];
    if (!OppositePolarity(a, b)) return;
    // A stripe parts the same two surfaces twice: its sides' contrasts agree.
    const double contrast_ratio = std::max(a.gradient_magnitude, b.gradient_magnitude) /
                                  std::min(a.gradient_magnitude, b.gradient_magnitude);
    if (!(contrast_ratio <= o.max_band_contrast_ratio)) return;
    double gap = 0;
    if (!ParallelAndClose(a, b, o, &gap)) return;
    for (const auto& [k, other] : {std::pair{i, j}, std::pair{j, i}}) {
      if (nearest[k] < 0 || gap < nearest_gap[k]) nearest[k] = other, nearest_gap[k] = gap;
    }
  };
  for (int s = 0; s < n; ++s) {
    // Forward in angle, wrapping past pi to the directions just above 0.
    for (int t = 1; t < n; ++t) {
      const auto& [angle_t, j] = by_angle[(s + t) % n];
      double diff = angle_t - by_angle[s].first;
      if (s + t >= n) diff += M_PI;
      if (diff > max_angle) break;
      consider(by_angle[s].second, j);
    }
  }
  std::vector<int> partner(n, -1);
  for (int i = 0; i < n; ++i) {
    if (nearest[i] >= 0 && nearest[nearest[i]] == i) partner[i] = nearest[i];
  }
  return partner;
}

std::vector<char> HasParallelTwin(const std::vector<Segment>& segments, const std::vector<int>& which,
                                  const FaceBorderOptions& o) {
  std::vector<char> claimed(segments.size(), 0);
  for (int i : which) claimed[i] = 1;
  std::vector<char> twin(which.size(), 0);
  for (size_t k = 0; k < which.size(); ++k) {
    const Segment& a = segments[which[k]];
    const Vector2 lo = a.p1.cwiseMin(a.p2).array() - o.max_gap_px;
    const Vector2 hi = a.p1.cwiseMax(a.p2).array() + o.max_gap_px;
    for (size_t j = 0; j < segments.size() && !twin[k]; ++j) {
      if (claimed[j]) continue;
      const Segment& b = segments[j];
      if ((b.p1.cwiseMax(b.p2).array() < lo.array()).any() || (b.p1.cwiseMin(b.p2).array() > hi.array()).any()) {
        continue;
      }
      double gap = 0;
      twin[k] = ParallelAndClose(a, b, o, &gap);
    }
  }
  return twin;
}

}  // namespace ulysse
