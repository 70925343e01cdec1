#pragma once
// Which parts of the model's edges a camera sees at a pose.
#include <vector>

#include "core/geometry/camera.h"
#include "core/scene/site_model.h"

namespace ulysse {

struct VisibilityOptions {
  double near_plane = 0.05;     // metres in front of the camera centre
  double image_margin_px = 0;   // clip to the image grown by this margin
  bool cull_back_faces = true;  // an edge whose faces all face away is hidden
  bool occlusion = true;        // hide parts behind the model's own faces
  double min_length_px = 1.0;   // drop visible pieces shorter than this
};

// One visible piece of a model edge (an edge partly hidden may give several).
struct VisibleEdge {
  int edge_id = -1;
  Vector3 P1, P2;  // world endpoints of the visible piece
  Vector2 p1, p2;  // their ideal-pixel projections
  // Where the faces it bounds that face the camera lie in the image: +1 left
  // of p1 -> p2 (cross(p2 - p1, q - p1) > 0), -1 right, 0 on both sides (a
  // crease seen from the front) or no face (a free line).
  int face_side = 0;
  bool crease = false;  // face_side 0 with faces on both sides
};

// Pieces come in edge id order, then along the edge from v1 to v2 (P1 is the
// end nearer v1). Exact clipping and occlusion intervals (no sampling); never
// throws. Cost: O(edges x faces) with bounding-box rejection, ~0.12 ms CPU for
// 192 edges x 96 faces (bench/visibility.cc).
std::vector<VisibleEdge> VisibleEdges(const SiteModel& model, const Camera& camera,
                                      const Rigid3& cam_from_world,
                                      const VisibilityOptions& options = {});

}  // namespace ulysse
