#include "core/tracking/m4_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "core/tracking/face_border.h"
#include "core/tracking/m3_matching.h"

namespace ulysse {

std::vector<M4Match> MatchM4(const std::vector<VisibleEdge>& visible,
                             const std::vector<Segment>& segments,
                             const std::map<int, Segment>& previous, const M4MatchOptions& o,
                             const std::vector<int>& band_partner, const std::set<int>& doubtful_previous) {
  // Every passing (edge piece, segment) pair; each piece's pairs are contiguous.
  std::vector<M4Match> all;
  std::vector<std::pair<size_t, size_t>> range_of_piece(visible.size(), {0, 0});
  for (size_t piece = 0; piece < visible.size(); ++piece) {
    const VisibleEdge& v = visible[piece];
    range_of_piece[piece].first = all.size();
    const double edge_length = (v.p2 - v.p1).norm();
    if (edge_length < 1e-6) {
      range_of_piece[piece].second = all.size();
      continue;
    }
    const auto prev = previous.find(v.edge_id);
    for (size_t i = 0; i < segments.size(); ++i) {
      const Segment& s = segments[i];
      const double seg_length = (s.p2 - s.p1).norm();
      if (seg_length < o.min_length_px) continue;
      const double distance =
          0.5 * (PointLineDistance(s.p1, v.p1, v.p2) + PointLineDistance(s.p2, v.p1, v.p2));
      if (!(distance <= o.max_distance_px)) continue;
      const double angle = LineAngleDeg(v.p1, v.p2, s.p1, s.p2);
      if (!(angle <= o.max_angle_deg)) continue;
      const double overlap =
          CoveredLength(v.p1, v.p2, s.p1, s.p2) / std::min(edge_length, seg_length);
      if (!(overlap >= o.min_overlap_fraction) || overlap <= 0) continue;
      if (o.check_gradient && prev != previous.end() &&
          !SimilarGradient(s, prev->second, o.max_gradient_angle_deg,
                           o.max_gradient_magnitude_ratio)) {
        continue;
      }
      M4Match m;
      m.edge_id = v.edge_id;
      m.segment_index = static_cast<int>(i);
      m.cost = distance / o.max_distance_px + angle / o.max_angle_deg +
               (1.0 - std::min(1.0, overlap));
      m.match.edge_id = v.edge_id;
      m.match.P1 = v.P1;
      m.match.P2 = v.P2;
      m.match.s1 = s.p1;
      m.match.s2 = s.p2;
      all.push_back(m);
    }
    range_of_piece[piece].second = all.size();
  }
  const bool bands = band_partner.size() == segments.size();
  // The lowest cost of each segment over the edges: the edge that explains it.
  std::vector<double> best_cost(segments.size(), std::numeric_limits<double>::infinity());
  std::vector<int> best_edge(bands ? segments.size() : 0, -1);  // only the band test reads it
  for (const M4Match& m : all) {
    if (!(m.cost < best_cost[m.segment_index])) continue;
    best_cost[m.segment_index] = m.cost;
    if (bands) best_edge[m.segment_index] = m.edge_id;
  }
  // The side of a band inside an edge's face is not the edge's own, unless
  // another edge explains the band's other side. Where the edge was matched at
  // the previous step the gradient test has already held the candidate to
  // that segment's polarity: of a border and a stripe's near side (whose far
  // side went undetected) the border passes it and the stripe does not. Not
  // when that match is doubtful: a stripe's side matched while the pose was
  // in doubt would be held to its own polarity, frame after frame
  // (airlock-610 with paint: 4 matches, two of them stripes, 7 cm and 1.4
  // deg off for 14 frames).
  auto in_band = [&](const VisibleEdge& edge, int segment) {
    if (!bands || band_partner[segment] < 0) return false;
    if (HoldsTrustedPolarity(edge.edge_id, previous, doubtful_previous, o.check_gradient)) return false;
    const int partner = band_partner[segment];
    const int other = best_edge[partner];
    return (other < 0 || other == edge.edge_id) && OnFaceSide(edge, segments[segment], segments[partner]);
  };

  std::vector<M4Match> pairs;
  std::vector<int> candidates;    // one piece's segments
  std::vector<char> may_be_outer;  // ...that no other edge explains better
  std::vector<char> inside;        // ...that lie inside the piece's face
  for (size_t piece = 0; piece < visible.size(); ++piece) {
    const auto [begin, end] = range_of_piece[piece];
    candidates.clear();
    may_be_outer.clear();
    for (size_t k = begin; k < end; ++k) {
      candidates.push_back(all[k].segment_index);
      may_be_outer.push_back(all[k].cost <= best_cost[all[k].segment_index] + 1e-9);
    }
    MarkLinesInsideFace(visible[piece], segments, o.face_border, candidates, may_be_outer, &inside);
    for (size_t k = begin; k < end; ++k) {
      if (!inside[k - begin] && !in_band(visible[piece], all[k].segment_index)) pairs.push_back(all[k]);
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const M4Match& a, const M4Match& b) { return a.cost < b.cost; });
  std::set<int> used_edges, used_segments;
  std::vector<M4Match> out;
  for (const M4Match& m : pairs) {
    if (used_edges.count(m.edge_id) || used_segments.count(m.segment_index)) continue;
    used_edges.insert(m.edge_id);
    used_segments.insert(m.segment_index);
    out.push_back(m);
  }
  std::sort(out.begin(), out.end(),
            [](const M4Match& a, const M4Match& b) { return a.edge_id < b.edge_id; });
  return out;
}

M4LoopResult RunM4Loop(const Rigid3& initial, const M4MatchFunction& match,
                       const M4SolveFunction& solve, const M4LoopOptions& o) {
  M4LoopResult r;
  r.cam_from_world = initial;
  double threshold = o.max_distance_px * std::max(1.0, o.coarse_distance_scale);
  int previous_count = -1;
  double previous_threshold = -1;
  for (int round = 0; round < o.max_rounds; ++round) {
    std::vector<M4Match> matches = match(r.cam_from_world, threshold);
    const int count = static_cast<int>(matches.size());
    r.counts.push_back(count);
    r.thresholds.push_back(threshold);
    r.rounds = round + 1;
    if (count < o.min_matches) {
      r.ok = false;
      r.message = std::to_string(count) + " matched edges at " +
                  std::to_string(static_cast<int>(std::lround(threshold))) + " px (need " +
                  std::to_string(o.min_matches) + ")";
      // Keep the last solved state: matches of the previous round if any.
      return r;
    }
    const bool fine = threshold <= o.max_distance_px;
    const bool stable = fine && previous_threshold <= o.max_distance_px &&
                        previous_threshold > 0 && count == previous_count;
    const bool last = stable || round + 1 == o.max_rounds;
    r.summary = solve(matches, r.cam_from_world, last);
    if (r.summary.cam_from_world.IsFinite()) r.cam_from_world = r.summary.cam_from_world;
    r.matches = std::move(matches);
    if (stable) {
      r.ok = true;
      r.message = "match count stable at " + std::to_string(count);
      return r;
    }
    previous_count = count;
    previous_threshold = threshold;
    threshold = std::max(o.max_distance_px, 0.5 * threshold);
  }
  r.ok = true;
  r.message = "stopped after " + std::to_string(o.max_rounds) + " rounds, count " +
              std::to_string(r.counts.back());
  return r;
}

}  // namespace ulysse
