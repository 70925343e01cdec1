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

}  // namespace ulysse
