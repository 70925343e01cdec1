#pragma once
// M4 (paper): every visible model edge is a candidate; each takes its best
// image segment; M2 runs a few iterations; the edges are re-matched at the new
// pose; and so on until the number of matched edges stops changing.
#include <functional>
#include <map>
#include <set>
#include <vector>

#include "core/estimators/line_pose.h"
#include "core/features/segment.h"
#include "core/scene/visibility.h"
#include "core/tracking/face_border.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct M4MatchOptions {
  double max_distance_px = 8;      // mean distance of the segment's endpoints to the projected line
  double max_angle_deg = 10;
  double min_length_px = 15;       // the segment's length
  double min_overlap_fraction = 0.2;  // covered length / the shorter of segment and projected piece
  bool check_gradient = true;      // against `previous` when the edge has an entry there
  double max_gradient_angle_deg = 45;
  double max_gradient_magnitude_ratio = 0.33;
  FaceBorderOptions face_border;   // of an edge's candidates, those inside its face are refused
};

struct M4Match {
  int edge_id = -1;
  int segment_index = -1;
  double cost = 0;  // distance/max + angle/max + (1 - overlap): lower is better
  LineMatch match;  // world endpoints of the visible piece, segment endpoints (ideal px)
};

// Whether the gradient test holds `edge_id` to the polarity of a match that a
// frame which passed its checks stands behind: matched at the previous step
// and not in `doubtful_previous`. Such an edge is spared the band test, and
// its new match is no more doubtful than the one it was held to.
inline bool HoldsTrustedPolarity(int edge_id, const std::map<int, Segment>& previous,
                                 const std::set<int>& doubtful_previous, bool check_gradient) {
  return check_gradient && previous.count(edge_id) > 0 && doubtful_previous.count(edge_id) == 0;
}

// Best segment per visible edge (one segment per edge and one edge per
// segment, greedily by cost; a segment may serve several collinear pieces of
// its own edge). `previous`: the segments matched per edge at the previous
// step, for the gradient test. Of two candidates of an edge that run
// parallel and close, the one inside the edge's face is refused
// (face_border.h). So is a side of a thin band inside the face whose other
// side no other edge explains better (`band_partner`: FindBandPartners of
// `segments`, empty unless face_border.refuse_bands), unless
// HoldsTrustedPolarity spares the edge. Sorted by edge id.
std::vector<M4Match> MatchM4(const std::vector<VisibleEdge>& visible,
                             const std::vector<Segment>& segments,
                             const std::map<int, Segment>& previous, const M4MatchOptions& options,
                             const std::vector<int>& band_partner = {},
                             const std::set<int>& doubtful_previous = {});

// The re-match loop, with matching and solving passed in so that the stopping
// rule is testable on its own.
//   match(cam_from_world, distance_threshold_px) -> matches at that pose
//   solve(matches, initial_cam_from_world, final_round) -> M2 summary
struct M4LoopOptions {
  double max_distance_px = 8;      // the final (fine) threshold
  double coarse_distance_scale = 3.0;  // first round threshold = this * max_distance_px
  int max_rounds = 10;
  int min_matches = 3;             // below: stop, failed
};

struct M4LoopResult {
  bool ok = false;                 // stopped on a stable count with >= min_matches
  std::string message;
  Rigid3 cam_from_world;
  std::vector<M4Match> matches;
  LinePoseSummary summary;         // of the last M2 run, on `matches`
  int rounds = 0;                  // matchings done
  std::vector<int> counts;         // matched edges per round
  std::vector<double> thresholds;  // distance threshold per round
};

using M4MatchFunction = std::function<std::vector<M4Match>(const Rigid3&, double)>;
using M4SolveFunction =
    std::function<LinePoseSummary(const std::vector<M4Match>&, const Rigid3&, bool)>;

// Round r matches at threshold t_r (t_0 = coarse * max, halved each round,
// never below max), then solves. The loop stops when, at the fine threshold,
// the count equals the previous round's count (the paper's rule): that round's
// solve is the last and gets final_round = true. Also stops at max_rounds
// (ok, message says so) or when fewer than min_matches match (not ok).
M4LoopResult RunM4Loop(const Rigid3& initial_cam_from_world, const M4MatchFunction& match,
                       const M4SolveFunction& solve, const M4LoopOptions& options);

}  // namespace ulysse
