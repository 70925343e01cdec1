#pragma once
// The integrity figures as text, for overlays: an operator looking at a frame
// sees why it got its status.
#include <string>

#include "core/tracking/localizer.h"

namespace ulysse {

// "odometry 2.2/4.1 sigma  rival 45% 0.90 m away  cover 79%  spread 100%  sd 7 mm 0.12 deg  fused"
// (innovation / gate; the best rival's support against the estimate's;
// matched share of the visible edges; their reach over the image; the pose's
// one-sigma; whether the track took the estimate). Figures that do not apply
// are left out.
std::string IntegrityText(const IntegrityFigures& figures);

// "showing the last trusted pose, 12 frames (6.0 s) old"
std::string LastTrustedText(long long age_frames, double age_s);

}  // namespace ulysse
