#pragma once
// Scoring of an estimated trajectory against ground truth (`ulysse eval`,
// `ulysse track`). Both are world_from_cam; each estimate is paired with the
// ground-truth pose of nearest timestamp, if within the tolerance.
#include <string>
#include <vector>

#include "core/io/sequence.h"

namespace ulysse {

struct FrameError {
  double timestamp = 0;            // of the estimate
  double groundtruth_timestamp = 0;
  double translation_m = 0;        // distance between the camera positions
  double rotation_deg = 0;         // angle of the relative rotation
  bool success = false;            // translation_m <= max_t_m and rotation_deg <= max_r_deg
};

struct ErrorStats {
  double mean = 0, median = 0, rms = 0, max = 0;  // all 0 when nothing was matched
};

struct TrajectoryErrors {
  int estimate_count = 0;     // poses in the estimate
  int groundtruth_count = 0;  // poses in the ground truth
  int matched = 0;            // estimates with a ground-truth pose within the tolerance
  int non_finite = 0;         // matched estimates with NaN/inf poses: failures, left out of the stats
  int success = 0;            // matched frames within both thresholds
  double success_rate = 0;    // success / matched (0 when nothing matched)
  double max_t_m = 0, max_r_deg = 0;
  ErrorStats translation_m;   // over the matched, finite frames
  ErrorStats rotation_deg;
  std::vector<FrameError> frames;  // matched frames, in the estimate's order

  // One line: "matched 49/49, success 47 (95.9%), t mean 0.004 m ..., r mean 0.3 deg ...".
  std::string Summary() const;
};

// An estimate with duplicate timestamps is scored once per entry; the ground
// truth need not be sorted.
TrajectoryErrors CompareTrajectories(const std::vector<StampedPose>& estimate,
                                     const std::vector<StampedPose>& groundtruth,
                                     double max_t_m = 0.05, double max_r_deg = 1.0,
                                     double timestamp_tolerance = 1e-3);

}  // namespace ulysse
