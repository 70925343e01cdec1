#pragma once
// Straight image segments and the detectors that find them.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry/rigid3.h"

namespace ulysse {

struct Segment {
  Vector2 p1 = Vector2::Zero(), p2 = Vector2::Zero();  // sub-pixel endpoints
  double length = 0;
  Vector2 direction = Vector2::UnitX();  // unit, p1 -> p2
  // Image gradient at the segment's middle: orientation (radians, atan2(gy, gx))
  // and magnitude (gray levels per pixel, Sobel normalised).
  double gradient_angle = 0;
  double gradient_magnitude = 0;
};

// Sets length, direction from p1/p2.
void UpdateGeometry(Segment* segment);

}  // namespace ulysse
