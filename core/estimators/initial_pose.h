#pragma once
// The paper's first step: from >= 3 correspondences, M1 on triplets, the
// paper's filters, the candidate with the least M2 error over all
// correspondences, refined with M2.
#include <string>
#include <vector>

#include "core/estimators/line_pose.h"
#include "core/estimators/p3l.h"

namespace ulysse {

struct InitialPoseOptions {
  int max_triplets = 2000;  // triplets tried (all of them below this count)
  P3LFilterOptions filters;
  LinePoseOptions refine;   // M2 options for the final refinement
};

struct InitialPoseCandidate {
  Rigid3 cam_from_world;
  std::array<int, 3> triplet{};   // indices into the correspondences
  double mean_error_px = 0;       // over all correspondences, before refinement
};

struct InitialPoseResult {
  bool ok = false;
  std::string message;
  std::vector<InitialPoseCandidate> candidates;  // every filtered M1 solution
  int chosen = -1;                               // index into candidates
  LinePoseSummary refined;                       // M2 from the chosen candidate
};

InitialPoseResult EstimateInitialPose(const std::vector<LineMatch>& correspondences,
                                      const Camera& camera,
                                      const InitialPoseOptions& options = {});

}  // namespace ulysse
