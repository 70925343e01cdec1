#pragma once
// M4 from one starting pose as the tracker runs it: the paper's re-match
// loop (m4_matching.h) with M2 in batches, then the residual-based rejection
// of clutter matches, and what the outcome says about the image: how many
// visible edges it explains, how much of their length, how spread over the
// image. Shared by tracking, the rival checks and global localization.
#include <string>
#include <vector>

#include "core/estimators/line_pose.h"
#include "core/tracking/frame_evidence.h"
#include "core/tracking/m4_matching.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct M4RefineOptions {
  M4MatchOptions match;        // its max_distance_px is replaced by the loop's per round
  M4LoopOptions loop;
  LinePoseOptions m2;          // per round (iterations_per_round); covariance on the last
  VisibilityOptions visibility;
  // After the loop: matches whose residual exceeds max(reject_residual_px,
  // reject_median_scale * median) are dropped and M2 runs once more
  // (reject_residual_px 0: off).
  double reject_residual_px = 2.0;
  double reject_median_scale = 3.0;
  // Matches whose residual is at most this count in support_px.
  double support_residual_px = 3.0;
  // With m2's prior: a final fit of fewer than prior_noise_max_matches
  // matches whose mean error exceeds the prior's pixel_sigma is solved again
  // with the prior weighed against that error (at most prior_max_pixel_sigma),
  // as noisy as the fit shows itself; 0: never.
  int prior_noise_max_matches = 0;
  double prior_max_pixel_sigma = 3.0;
};

// The tracker config's M4 settings; `init`: the first frame (no gradient
// test). Planar motion keeps M2 planar on the first frame too: the camera's
// height and tilt are known (the mount, else the given pose; the Localizer
// starts from the mount's), and a free fit let
// a warehouse's vertical structure pull the height 5-7 cm off with a 4 mm
// sigma, reported OK for 16 frames. `distance_scale` widens the loop's
// thresholds (after LOST).
M4RefineOptions MakeM4RefineOptions(const TrackerConfig& config, bool init, bool planar, const Vector3& up,
                                    double distance_scale = 1.0);

struct M4Outcome {
  bool valid = false;          // a pose with >= loop.min_matches matches came out
  std::string failure;         // why not valid
  Rigid3 cam_from_world;
  std::vector<M4Match> matches;
  LinePoseSummary summary;     // of the last M2 run, on `matches`
  int rounds = 0;
  int visible = 0;             // distinct model edges visible at the final pose (pieces >= min length);
                               // not valid: at the pose of the round that stopped it
  int failed_matches = 0;      // not valid: the edges that round matched (too few)
  double support_px = 0;       // image length explained: covered length of the matches within support_residual_px
  double visible_length_px = 0;  // length of the visible pieces >= min length
  double coverage = 0;         // matched edges / visible edges
  double spread = 0;           // image cells (4 x 4) reached by matches / reached by visible edges
  double time_ms = 0;
};

M4Outcome RefineM4(const FrameEvidence& evidence, const Rigid3& world_from_cam_start,
                   const M4RefineOptions& options);

}  // namespace ulysse
