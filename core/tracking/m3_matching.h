#pragma once
// M3's matching conditions (paper, section on prediction and matching): which
// image segments may correspond to a model edge projected at the predicted
// pose, and their score
//   C = 0.5 (thdD - D)/thdD + 0.25 (thdA - dA)/thdA + 0.25 R/L.
// Also the small 2D helpers M4 shares.
#include <string>
#include <vector>

#include "core/estimators/line_match.h"
#include "core/features/segment.h"
#include "core/scene/visibility.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

// Distance of q to the infinite line through a and b (a != b).
double PointLineDistance(const Vector2& q, const Vector2& a, const Vector2& b);
// Angle in degrees, in [0, 90], between the lines a1a2 and b1b2.
double LineAngleDeg(const Vector2& a1, const Vector2& a2, const Vector2& b1, const Vector2& b2);
// Length of the part of segment [p1, p2] covered by the orthogonal projection
// of segment [s1, s2] onto it.
double CoveredLength(const Vector2& p1, const Vector2& p2, const Vector2& s1, const Vector2& s2);
// Gradient at the middle of `segment` similar to `previous`: orientations
// within max_angle_deg (polarity counts: opposite gradients differ by 180),
// |m - m_prev| <= max_ratio * m_prev. True when `previous` has no gradient.
bool SimilarGradient(const Segment& segment, const Segment& previous, double max_angle_deg,
                     double max_ratio);

struct M3Test {
  bool ok = false;
  std::string failed;  // the first condition that failed: "distance", "angle", "length", "gradient"
  double distance_px = 0;  // D
  double angle_deg = 0;    // dA
  double covered_px = 0;   // R
  double edge_length_px = 0;  // L
  double score = 0;        // C (computed even when a condition fails)
};

double M3Score(double distance_px, double angle_deg, double covered_px, double edge_length_px,
               const M3MatchOptions& options);

// The conditions for one projected edge [p1, p2] (ideal px) and one segment
// (ideal px, gradient from the image). `previous` is the segment matched to
// the edge at the previous step (nullptr: no gradient test).
M3Test TestM3Candidate(const Vector2& p1, const Vector2& p2, const Segment& segment,
                       const Segment* previous, const M3MatchOptions& options);

struct M3Candidate {
  int edge_id = -1;
  int segment_index = -1;
  double score = 0;
  LineMatch match;  // world endpoints of the visible piece, segment endpoints
};

struct PreviousMatch {
  int edge_id = -1;
  Segment segment;
};

// Candidates of every edge matched at the previous step and visible at the
// prediction: the `candidates_per_edge` best by score, sorted by decreasing
// score. Edges are returned grouped: *per_edge[i] lists the candidates of one
// edge, best first; edges ordered by their best score.
std::vector<std::vector<M3Candidate>> FindM3Candidates(const std::vector<VisibleEdge>& visible,
                                                       const std::vector<Segment>& segments,
                                                       const std::vector<PreviousMatch>& previous,
                                                       const M3MatchOptions& options);

}  // namespace ulysse
