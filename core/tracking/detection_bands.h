#pragma once
// The part of the image a tracking step searches for segments when its
// prediction is trusted (issue 12): a band around each model edge visible at
// the predicted pose, as wide as M4's matching distance plus the prediction's
// uncertainty across that edge (the motion filter's covariance projected into
// the image), marked as tiles of a DetectionMask.
#include <vector>

#include "core/features/detection_mask.h"
#include "core/geometry/camera.h"
#include "core/geometry/rigid3.h"
#include "core/scene/visibility.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct DetectionBands {
  double coverage = 0;          // share of the image in the mask's regions
  double max_half_width_px = 0; // the widest band's half width
};

// Standard deviation (ideal pixels) of the projection of world point P across
// the direction `normal` (unit, image), under a covariance of world_from_cam
// in the motion filter's convention: ROS order, the camera centre's
// displacement then the world rotation vector.
double ProjectedSigmaPx(const Camera& camera, const Rigid3& world_from_cam, const Matrix6& covariance,
                        const Vector3& P, const Vector2& normal);

// Resets *mask to the camera's image and marks the bands of `visible` (the
// edge pieces at world_from_cam, ideal pixels), their half width
// max(options.min_half_width_px, match_distance_px + min(options.sigma_scale
// * sigma, options.observed_error_scale * observed_error_px)) with sigma from
// ProjectedSigmaPx at each end of the piece (observed_error_px NaN, or the
// scale 0: sigma alone). The bands are drawn in the real (distorted) image,
// where detection runs.
DetectionBands MarkDetectionBands(const std::vector<VisibleEdge>& visible, const Camera& camera,
                                  const Rigid3& world_from_cam, const Matrix6& covariance, double match_distance_px,
                                  double observed_error_px, const DetectionBandOptions& options,
                                  DetectionMask* mask);

}  // namespace ulysse
