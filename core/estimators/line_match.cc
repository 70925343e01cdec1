#include "core/estimators/line_match.h"

#include <cmath>
#include <limits>

namespace ulysse {

Vector3 InterpretationPlaneNormal(const Camera& camera, const Vector2& s1, const Vector2& s2) {
  return camera.Ray(s1).cross(camera.Ray(s2)).normalized();
}

Vector2 EndpointLineDistances(const Camera& camera, const Rigid3& cam_from_world,
                              const LineMatch& match) {
  // Support line in homogeneous pixel coordinates, normalised so that l.x^2 + l.y^2 = 1.
  Eigen::Vector3d l = Eigen::Vector3d(match.s1.x(), match.s1.y(), 1.0)
                          .cross(Eigen::Vector3d(match.s2.x(), match.s2.y(), 1.0));
  l /= l.head<2>().norm();
  Vector2 d;
  const Vector3 ends[2] = {cam_from_world * match.P1, cam_from_world * match.P2};
  for (int i = 0; i < 2; ++i) {
    if (ends[i].z() <= 0) {
      d[i] = std::numeric_limits<double>::infinity();
      continue;
    }
    const Vector2 p = camera.ProjectIdeal(ends[i]);
    d[i] = std::abs(l.dot(Eigen::Vector3d(p.x(), p.y(), 1.0)));
  }
  return d;
}

}  // namespace ulysse
