#include "core/tracking/m3_matching.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace ulysse {

double PointLineDistance(const Vector2& q, const Vector2& a, const Vector2& b) {
  const Vector2 d = b - a;
  const double n = d.norm();
  if (n < 1e-12) return (q - a).norm();
  return std::abs(d.x() * (q.y() - a.y()) - d.y() * (q.x() - a.x())) / n;
}

double LineAngleDeg(const Vector2& a1, const Vector2& a2, const Vector2& b1, const Vector2& b2) {
  const Vector2 u = a2 - a1, v = b2 - b1;
  const double nu = u.norm(), nv = v.norm();
  if (nu < 1e-12 || nv < 1e-12) return 90.0;
  const double c = std::min(1.0, std::abs(u.dot(v)) / (nu * nv));
  return Rad2Deg(std::acos(c));
}

double CoveredLength(const Vector2& p1, const Vector2& p2, const Vector2& s1, const Vector2& s2) {
  const Vector2 d = p2 - p1;
  const double L = d.norm();
  if (L < 1e-12) return 0;
  const Vector2 u = d / L;
  double a = u.dot(s1 - p1), b = u.dot(s2 - p1);
  if (a > b) std::swap(a, b);
  return std::max(0.0, std::min(b, L) - std::max(a, 0.0));
}

bool SimilarGradient(const Segment& segment, const Segment& previous, double max_angle_deg,
                     double max_ratio) {
  if (!(previous.gradient_magnitude > 0)) return true;
  double diff = std::abs(segment.gradient_angle - previous.gradient_angle);
  diff = std::fmod(diff, 2 * M_PI);
  if (diff > M_PI) diff = 2 * M_PI - diff;
  if (!(Rad2Deg(diff) <= max_angle_deg)) return false;
  return std::abs(segment.gradient_magnitude - previous.gradient_magnitude) <=
         max_ratio * previous.gradient_magnitude;
}

double M3Score(double D, double dA, double R, double L, const M3MatchOptions& o) {
  const double coverage = L > 0 ? std::clamp(R / L, 0.0, 1.0) : 0.0;
  return 0.5 * (o.max_distance_px - D) / o.max_distance_px +
         0.25 * (o.max_angle_deg - dA) / o.max_angle_deg + 0.25 * coverage;
}

M3Test TestM3Candidate(const Vector2& p1, const Vector2& p2, const Segment& s,
                       const Segment* previous, const M3MatchOptions& o) {
  M3Test t;
  t.edge_length_px = (p2 - p1).norm();
  t.distance_px = PointLineDistance(s.p1, p1, p2) + PointLineDistance(s.p2, p1, p2);
  t.angle_deg = LineAngleDeg(p1, p2, s.p1, s.p2);
  t.covered_px = CoveredLength(p1, p2, s.p1, s.p2);
  t.score = M3Score(t.distance_px, t.angle_deg, t.covered_px, t.edge_length_px, o);
  const double seg_length = (s.p2 - s.p1).norm();
  if (!(t.edge_length_px >= o.min_length_px) || !(seg_length >= o.min_length_px)) {
    t.failed = "length";
  } else if (!(t.distance_px < o.max_distance_px)) {
    t.failed = "distance";
  } else if (!(t.angle_deg < o.max_angle_deg)) {
    t.failed = "angle";
  } else if (previous &&
             !SimilarGradient(s, *previous, o.max_gradient_angle_deg,
                              o.max_gradient_magnitude_ratio)) {
    t.failed = "gradient";
  } else {
    t.ok = true;
  }
  return t;
}

std::vector<std::vector<M3Candidate>> FindM3Candidates(const std::vector<VisibleEdge>& visible,
                                                       const std::vector<Segment>& segments,
                                                       const std::vector<PreviousMatch>& previous,
                                                       const M3MatchOptions& options) {
  std::map<int, const Segment*> prev_by_edge;
  for (const auto& p : previous) prev_by_edge[p.edge_id] = &p.segment;
  std::map<int, std::vector<M3Candidate>> by_edge;
  for (const VisibleEdge& v : visible) {
    const auto prev = prev_by_edge.find(v.edge_id);
    if (prev == prev_by_edge.end()) continue;  // only edges matched at the previous step
    if ((v.p2 - v.p1).norm() < options.min_length_px) continue;
    for (size_t i = 0; i < segments.size(); ++i) {
      const M3Test t = TestM3Candidate(v.p1, v.p2, segments[i], prev->second, options);
      if (!t.ok) continue;
      auto& list = by_edge[v.edge_id];
      // A segment may pass for two pieces of one edge: keep its better score.
      auto same = std::find_if(list.begin(), list.end(), [&](const M3Candidate& c) {
        return c.segment_index == static_cast<int>(i);
      });
      if (same != list.end() && same->score >= t.score) continue;
      M3Candidate c;
      c.edge_id = v.edge_id;
      c.segment_index = static_cast<int>(i);
      c.score = t.score;
      c.match.edge_id = v.edge_id;
      c.match.P1 = v.P1;
      c.match.P2 = v.P2;
      c.match.s1 = segments[i].p1;
      c.match.s2 = segments[i].p2;
      if (same != list.end()) {
        *same = c;
      } else {
        list.push_back(c);
      }
    }
  }
  std::vector<std::vector<M3Candidate>> out;
  for (auto& [id, list] : by_edge) {
    std::sort(list.begin(), list.end(),
              [](const M3Candidate& a, const M3Candidate& b) { return a.score > b.score; });
    if (static_cast<int>(list.size()) > options.candidates_per_edge) {
      list.resize(options.candidates_per_edge);
    }
    out.push_back(std::move(list));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.front().score > b.front().score;
  });
  return out;
}

}  // namespace ulysse
