#include "core/geometry/rigid3.h"

#include <cmath>

namespace ulysse {

Eigen::Matrix<double, 3, 4> Rigid3::Matrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = RotationMatrix();
  m.col(3) = translation;
  return m;
}

Rigid3 Rigid3::operator*(const Rigid3& b_from_c) const {
  return Rigid3(rotation * b_from_c.rotation, rotation * b_from_c.translation + translation);
}

Rigid3 Rigid3::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Rigid3(inv, -(inv * translation));
}

bool Rigid3::IsFinite() const {
  return rotation.coeffs().allFinite() && translation.allFinite() &&
         std::abs(rotation.norm() - 1.0) < 1e-6;
}

double RotationDistanceDeg(const Rigid3& a, const Rigid3& b) {
  return Rad2Deg(a.rotation.angularDistance(b.rotation));
}

double PositionDistance(const Rigid3& world_from_cam_a, const Rigid3& world_from_cam_b) {
  return (world_from_cam_a.translation - world_from_cam_b.translation).norm();
}

Matrix3 AxisAngle(const Vector3& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

Vector3 RotationVector(const Matrix3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Vector6 WorldPerturbation(const Rigid3& from, const Rigid3& to) {
  Vector6 x;
  x.head<3>() = to.translation - from.translation;
  x.tail<3>() = RotationVector(to.RotationMatrix() * from.RotationMatrix().transpose());
  return x;
}

Matrix3 Skew(const Vector3& v) {
  Matrix3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace ulysse
