#pragma once
// Rigid transforms. A Rigid3 named `b_from_a` maps coordinates of frame a into
// frame b: x_b = rotation * x_a + translation. The project speaks of two poses:
// `cam_from_world` (world-to-camera, what projection needs) and
// `world_from_cam` (the camera's pose in the model frame, what TUM files hold).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ulysse {

using Vector2 = Eigen::Vector2d;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Vector3 translation = Vector3::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& q, const Vector3& t) : rotation(q.normalized()), translation(t) {}
  Rigid3(const Matrix3& R, const Vector3& t) : rotation(Eigen::Quaterniond(R).normalized()), translation(t) {}

  Matrix3 RotationMatrix() const { return rotation.toRotationMatrix(); }
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;

  Vector3 operator*(const Vector3& x) const { return rotation * x + translation; }
  // Composition: a_from_b * b_from_c = a_from_c.
  Rigid3 operator*(const Rigid3& b_from_c) const;
  Rigid3 Inverse() const;

  bool IsFinite() const;
};

// Angle in degrees of the rotation that takes a to b.
double RotationDistanceDeg(const Rigid3& a, const Rigid3& b);
// Distance in metres between the translations of two world_from_cam poses
// (the camera positions).
double PositionDistance(const Rigid3& world_from_cam_a, const Rigid3& world_from_cam_b);

// Rotation of `angle_rad` about the unit `axis`.
Matrix3 AxisAngle(const Vector3& axis, double angle_rad);
// The cross-product matrix: Skew(v) * x = v.cross(x).
Matrix3 Skew(const Vector3& v);
// Rodrigues vector (axis * angle) of R.
Vector3 RotationVector(const Matrix3& R);
// The world-frame perturbation of world_from_cam poses that takes `from` to
// `to` (ROS order: the position's offset, then the rotation vector), as in
// M2's and the motion filter's covariances.
Vector6 WorldPerturbation(const Rigid3& from, const Rigid3& to);

inline double Deg2Rad(double deg) { return deg * 0.017453292519943295; }
inline double Rad2Deg(double rad) { return rad * 57.29577951308232; }

}  // namespace ulysse
