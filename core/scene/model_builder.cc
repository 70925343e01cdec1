#include "core/scene/model_builder.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/error.h"

namespace ulysse::scene {

Vector3 NewellVector(const std::vector<Vector3>& vertices, const std::vector<int>& polygon) {
  Vector3 n = Vector3::Zero();
  const size_t count = polygon.size();
  for (size_t k = 0; k < count; ++k) {
    const Vector3& a = vertices[polygon[k]];
    const Vector3& b = vertices[polygon[(k + 1) % count]];
    n.x() += (a.y() - b.y()) * (a.z() + b.z());
    n.y() += (a.z() - b.z()) * (a.x() + b.x());
    n.z() += (a.x() - b.x()) * (a.y() + b.y());
  }
  return n;
}

int ModelBuilder::AddFace(std::vector<int> polygon, const std::string& file, int line,
                          const std::string& what) {
  // A closing repetition of the first point ("5 0 1 2 3 0") is a common way of
  // writing a polygon; accept it as the same polygon.
  if (polygon.size() > 3 && polygon.front() == polygon.back()) polygon.pop_back();
  if (polygon.size() < 3) {
    throw ErrorAt(file, line, what + ": a face needs at least 3 points, got " +
                                  std::to_string(polygon.size()));
  }
  std::set<int> seen;
  for (int v : polygon) {
    if (!seen.insert(v).second) {
      throw ErrorAt(file, line, what + ": point " + std::to_string(v) + " appears twice");
    }
  }
  const Vector3 n = NewellVector(model_->vertices, polygon);
  // Zero area relative to the polygon's size (scale-free test).
  double extent2 = 0;
  for (size_t k = 1; k < polygon.size(); ++k) {
    extent2 = std::max(extent2, (model_->vertices[polygon[k]] - model_->vertices[polygon[0]]).squaredNorm());
  }
  if (!(n.norm() > 1e-10 * extent2) || extent2 == 0) {
    throw ErrorAt(file, line, what + ": degenerate face (zero area)");
  }
  ModelFace face;
  face.normal = n.normalized();
  // Visibility treats faces as planar; say so when one is not (beyond 0.1 % of its size).
  double off_plane = 0;
  for (int v : polygon) {
    off_plane = std::max(off_plane, std::abs(face.normal.dot(model_->vertices[v] - model_->vertices[polygon[0]])));
  }
  if (off_plane > 1e-3 * std::sqrt(extent2)) {
    model_->warnings.push_back(file + ":" + std::to_string(line) + ": " + what + " is not planar (a point is " +
                               std::to_string(off_plane) + " off its plane)");
  }
  face.vertices = std::move(polygon);
  model_->faces.push_back(std::move(face));
  return static_cast<int>(model_->faces.size()) - 1;
}

int ModelBuilder::AddEdge(int a, int b, int face) {
  const std::pair<int, int> key(std::min(a, b), std::max(a, b));
  auto it = edge_of_pair_.find(key);
  int id;
  if (it == edge_of_pair_.end()) {
    id = static_cast<int>(model_->edges.size());
    ModelEdge e;
    e.id = id;
    e.v1 = a;
    e.v2 = b;
    model_->edges.push_back(e);
    edge_of_pair_.emplace(key, id);
  } else {
    id = it->second;
  }
  if (face >= 0) {
    std::vector<int>& faces = model_->edges[id].faces;
    if (std::find(faces.begin(), faces.end(), face) == faces.end()) faces.push_back(face);
  }
  return id;
}

void ModelBuilder::AddFaceSides(int face) {
  const std::vector<int> polygon = model_->faces[face].vertices;
  for (size_t k = 0; k < polygon.size(); ++k) {
    AddEdge(polygon[k], polygon[(k + 1) % polygon.size()], face);
  }
}

}  // namespace ulysse::scene
