#pragma once
// Internal to core/scene: builds a SiteModel's faces (with their Newell
// normals, degenerate polygons rejected) and deduplicated edges, so that the
// .cao and .obj loaders share the same rules.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/scene/site_model.h"

namespace ulysse::scene {

// Newell's vector of a polygon: normal by right-hand winding, norm = 2 * area.
Vector3 NewellVector(const std::vector<Vector3>& vertices, const std::vector<int>& polygon);

class ModelBuilder {
 public:
  explicit ModelBuilder(SiteModel* model) : model_(model) {}

  // Appends a face; throws ErrorAt(file, line, "<what>: ...") when it has
  // fewer than 3 points, repeats a point, or has (numerically) zero area.
  // Returns its index.
  int AddFace(std::vector<int> polygon, const std::string& file, int line, const std::string& what);

  // The edge between vertices a and b (created on first use; unordered pair),
  // with `face` (>= 0) attached if not already. Returns its id.
  int AddEdge(int a, int b, int face = -1);

  // Every side of face `face` as an edge bounding it.
  void AddFaceSides(int face);

 private:
  SiteModel* model_;
  std::map<std::pair<int, int>, int> edge_of_pair_;
};

}  // namespace ulysse::scene
