#pragma once
// Polygonal approximation of an ordered curve by recursive split (Douglas-Peucker)
// and merge of adjacent collinear pieces, and total-least-squares refit of each
// straight piece.
#include <utility>
#include <vector>

#include "core/features/segment.h"

namespace ulysse {

struct LineFit {
  Vector2 centroid = Vector2::Zero();
  Vector2 direction = Vector2::UnitX();  // unit
  double max_residual = 0;               // largest orthogonal distance of a point
};

// Total least squares line through points[first..last] (inclusive, >= 2 points).
LineFit FitLine(const std::vector<Vector2>& points, int first, int last);

// Work buffers of SplitAndMerge, kept by the caller from one curve to the next.
struct SplitScratch {
  std::vector<std::pair<int, int>> stack, split;
  std::vector<Vector2> run;
};

// Pieces [first, last] (inclusive; adjacent pieces share their break point) such
// that every point is within `tolerance` of its piece: split at the farthest
// point from the chord, then merge neighbours whose union still fits a line.
// A closed curve (`closed`: its ends are neighbours) may be rotated in place so
// that no straight piece straddles its start. *pieces is replaced.
void SplitAndMerge(std::vector<Vector2>* points, double tolerance, bool closed, SplitScratch* scratch,
                   std::vector<std::pair<int, int>>* pieces);

// Segment of points[first..last]: TLS line refitted on the points within
// `inlier_px` of a first fit (rounded corners and stray pixels do not bend it),
// endpoints = the extreme inliers projected on the line.
Segment FitSegment(const std::vector<Vector2>& points, int first, int last, double inlier_px);

}  // namespace ulysse
