#pragma once
// How much of an expected image line (e.g. a projected model edge) detected
// segments cover: the scoring rule of bench/detectors and the detector tests.
#include <vector>

#include "core/features/segment.h"

namespace ulysse {

struct CoverageOptions {
  double max_distance_px = 2.0;  // both ends of the expected line within this of a segment's line
  double max_angle_deg = 3.0;    // and the segment this parallel to it
};

// Fraction in [0, 1] of the line a-b covered by the union of the orthogonal
// projections onto it of the segments that lie on it (per the options).
double CoveredFraction(const Vector2& a, const Vector2& b, const std::vector<Segment>& segments,
                       const CoverageOptions& options = {});

}  // namespace ulysse
