#include "core/tracking/face_border.h"

#include <algorithm>
#include <cmath>

#include "core/tracking/m3_matching.h"

namespace ulysse {
namespace {

double Cross(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }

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

}  // namespace ulysse
