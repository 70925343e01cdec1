#pragma once
// Choosing a few model edges to initialise a pose from, as an operator would:
// long, spread over the image, and along several 3D directions, so that
// triplets of them are not degenerate for M1 (parallel model edges are).
#include <vector>

#include "core/geometry/rigid3.h"

namespace ulysse {

struct EdgeCandidate {
  int edge_id = -1;
  Vector2 a = Vector2::Zero(), b = Vector2::Zero();  // the piece in the image, pixels
  Vector3 direction = Vector3::UnitX();               // the model edge's unit direction, world frame
};

struct EdgeSelectionOptions {
  int count = 8;
  double same_direction_deg = 15;  // edges closer than this in 3D count as one direction
  int min_directions = 3;          // take a new direction first until this many are covered
};

// Indices into `candidates`, at most one per edge id, best first.
std::vector<int> SelectSpreadEdges(const std::vector<EdgeCandidate>& candidates,
                                   double image_diagonal_px, const EdgeSelectionOptions& options = {});

}  // namespace ulysse
