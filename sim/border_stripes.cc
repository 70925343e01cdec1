#include "sim/border_stripes.h"

#include <cmath>

namespace ulysse::sim {
namespace {

constexpr double kLiftM = 0.001;  // off the face, along its normal

void AddQuad(SiteModel* scene, const Vector3 (&corners)[4], const Vector3& normal) {
  const int base = static_cast<int>(scene->vertices.size());
  for (const Vector3& c : corners) scene->vertices.push_back(c);
  ModelFace face;
  face.vertices = {base, base + 1, base + 2, base + 3};
  face.normal = normal;
  scene->faces.push_back(std::move(face));
}

}  // namespace

int AddBorderStripes(SiteModel* scene, const SiteModel& model, const BorderStripes& stripes) {
  if (!(stripes.inset_m > 0) || !(stripes.width_m > 0)) return 0;
  const double far = stripes.inset_m + stripes.width_m;
  int added = 0;
  for (const ModelFace& face : model.faces) {
    const size_t n = face.vertices.size();
    if (n < 3 || face.normal.norm() < 0.5) continue;
    Vector3 centroid = Vector3::Zero();
    for (int v : face.vertices) centroid += model.vertices[v];
    centroid /= static_cast<double>(n);
    for (size_t i = 0; i < n; ++i) {
      const Vector3& a = model.vertices[face.vertices[i]];
      const Vector3& b = model.vertices[face.vertices[(i + 1) % n]];
      const double length = (b - a).norm();
      if (length < 2 * far + stripes.width_m) continue;
      const Vector3 along = (b - a) / length;
      Vector3 inward = face.normal.cross(along).normalized();
      if (inward.dot(centroid - a) < 0) inward = -inward;
      // Only where the stripe's far side is still inside the face (a narrow
      // face, or a concave corner, gets none on that border).
      if (inward.dot(centroid - a) < far + stripes.width_m) continue;
      // Shortened by the inset at both ends: at right-angled corners the
      // stripes of neighbouring borders overlap, and none crosses a border.
      const Vector3 a0 = a + along * stripes.inset_m, b0 = b - along * stripes.inset_m;
      for (double side : {1.0, -1.0}) {
        const Vector3 lift = side * kLiftM * face.normal;
        const Vector3 quad[4] = {a0 + inward * stripes.inset_m + lift, b0 + inward * stripes.inset_m + lift,
                                 b0 + inward * far + lift, a0 + inward * far + lift};
        AddQuad(scene, quad, side * face.normal);
        ++added;
      }
    }
  }
  return added;
}

}  // namespace ulysse::sim
