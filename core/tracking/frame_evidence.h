#pragma once
// What every pose search on one frame shares: the model, the camera, the
// frame's segments (ideal pixels) and the segments matched to each edge at
// the previous step (for the gradient test). M4 (m4_refine.h), M3
// (m3_search.h), the rival checks and global localization read it.
#include <map>
#include <set>
#include <vector>

#include "core/features/segment.h"
#include "core/geometry/camera.h"
#include "core/scene/site_model.h"

namespace ulysse {

struct FrameEvidence {
  const SiteModel* model = nullptr;
  const Camera* camera = nullptr;
  std::vector<Segment> segments;     // ideal pixels, gradients measured in the image
  std::map<int, Segment> previous;   // edge id -> segment matched at the previous step
  // Edges of `previous` whose match no frame that passed its checks stands
  // behind (MatchedEdge::polarity_doubtful): M4's band test does not spare them.
  std::set<int> previous_doubtful;
};

}  // namespace ulysse
