#pragma once
// The site's CAD model: vertices, straight edges and planar faces, in the world
// (model) frame, metres.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/rigid3.h"

namespace ulysse {

struct ModelEdge {
  int id = 0;                 // stable: the index in SiteModel::edges
  int v1 = 0, v2 = 0;         // indices into SiteModel::vertices
  std::vector<int> faces;     // faces this edge bounds (empty: a free line, always visible)
};

struct ModelFace {
  std::vector<int> vertices;  // polygon, in order
  Vector3 normal = Vector3::Zero();  // unit, outward by the polygon's winding (right hand)
};

struct SiteModel {
  std::string name;
  std::vector<Vector3> vertices;  // index == the global .cao point index
  std::vector<ModelEdge> edges;
  std::vector<ModelFace> faces;
  std::vector<std::string> warnings;  // unsupported features read, with file:line

  // Edge whose endpoints are the .cao points i and j (either order).
  std::optional<int> EdgeByPoints(int i, int j) const;
};

}  // namespace ulysse
