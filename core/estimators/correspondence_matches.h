#pragma once
// Manual correspondences (model edge named by .cao points, segment in image
// pixels) turned into LineMatch for the pose solvers.
#include <vector>

#include "core/estimators/line_match.h"
#include "core/io/sequence.h"
#include "core/scene/site_model.h"

namespace ulysse {

// Throws ulysse::Error naming the correspondence (1-based) whose points are not
// an edge of the model or whose segment is degenerate or not finite.
std::vector<LineMatch> MatchesFromCorrespondences(const SiteModel& model, const Camera& camera,
                                                  const std::vector<Correspondence>& correspondences);

// Correspondences an operator could have clicked on an image taken at
// cam_from_world: the longest visible piece of each model edge, chosen long,
// spread and along several 3D directions (SelectSpreadEdges), projected into
// the image (distorted) with Gaussian noise of `noise_px` on each endpoint
// coordinate. `max_edges` 0 keeps every visible edge.
std::vector<Correspondence> CorrespondencesAtPose(const SiteModel& model, const Camera& camera,
                                                  const Rigid3& cam_from_world, int max_edges,
                                                  double noise_px, unsigned seed);

}  // namespace ulysse
