#include "core/estimators/p3l_parallel.h"

#include <algorithm>
#include <cmath>

namespace ulysse {
namespace {

// A rotation taking unit a to unit b (the shortest one; any works here since
// the rotation about b is solved for afterwards).
Matrix3 RotationBetween(const Vector3& a, const Vector3& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace

int SolveP3LTwoParallel(const P3LProblem& problem, const std::array<Vector3, 3>& v,
                        const std::array<Vector3, 3>& n, int i, int j, int k,
                        const Matrix3& planes_inverse, std::vector<Rigid3>* cam_from_world) {
  const Vector3 cross = n[i].cross(n[j]);
  if (cross.norm() < 1e-9) return -1;
  const Vector3 d0 = cross.normalized();
  const int before = static_cast<int>(cam_from_world->size());
  for (const double sign : {1.0, -1.0}) {
    const Vector3 d = sign * d0;  // R v_i
    const Matrix3 R0 = RotationBetween(v[i], d);
    // R = Rot(d, theta) R0 keeps R v_i = d; line k needs n_k . R v_k = 0:
    // a + b cos(theta) + c sin(theta) = 0 (Rodrigues' formula).
    const Vector3 w = R0 * v[k];
    const Vector3 w_along = d.dot(w) * d;
    const double a = n[k].dot(w_along);
    const double b = n[k].dot(w - w_along);
    const double c = n[k].dot(d.cross(w));
    const double r = std::hypot(b, c);
    if (r < 1e-12 || std::abs(a) > r) continue;  // no rotation about d works
    const double phi = std::atan2(c, b);
    const double delta = std::acos(std::clamp(-a / r, -1.0, 1.0));
    const int roots = delta < 1e-12 ? 1 : 2;
    for (int s = 0; s < roots; ++s) {
      const double theta = phi + (s == 0 ? delta : -delta);
      const Matrix3 R = Eigen::AngleAxisd(theta, d).toRotationMatrix() * R0;
      Vector3 rhs;
      for (int m = 0; m < 3; ++m) rhs[m] = -n[m].dot(R * problem.points[m]);
      cam_from_world->emplace_back(R, planes_inverse * rhs);
    }
  }
  (void)j;
  return static_cast<int>(cam_from_world->size()) - before;
}

}  // namespace ulysse
