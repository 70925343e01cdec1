#pragma once
// M3 (paper): candidate segments for the edges matched at the previous step,
// projected at the prediction (the paper's thresholds and score); M1 on
// triplets of them, best score first; the paper's filters and the motion
// bounds; a vote on the motion from the prediction (planar: Ry, Tx, Tz; free:
// all six). The peak, and the runner-up (a clearly different pose that also
// gathered votes: a rival the integrity check weighs).
#include <optional>
#include <vector>

#include "core/geometry/rigid3.h"
#include "core/io/sequence.h"
#include "core/tracking/frame_evidence.h"
#include "core/tracking/m3_matching.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct M3SearchResult {
  std::optional<Rigid3> peak;       // world_from_cam
  std::optional<Rigid3> runner_up;  // world_from_cam of the best cell not next to the peak
  int candidates = 0, triplets = 0, solutions = 0;
  int peak_votes = 0, runner_up_votes = 0;
  double time_ms = 0;
};

// `previous_matches`: edges and segments of the previous step; `previous`:
// its pose (the motion bounds are measured from it, widened by `widen`).
M3SearchResult SearchM3(const FrameEvidence& evidence, const std::vector<PreviousMatch>& previous_matches,
                        const Rigid3& previous, const Rigid3& predicted, MotionModel motion, const Vector3& up,
                        const M3Options& options, double widen);

}  // namespace ulysse
