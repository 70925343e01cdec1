#include "core/tracking/motion_params.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "core/geometry/attitude.h"

namespace ulysse {

Matrix3 MotionFrame(const Rigid3& world_from_cam_ref, MotionModel model, const Vector3& up) {
  const Matrix3 R = world_from_cam_ref.RotationMatrix();
  if (model == MotionModel::kFree || up.norm() < 1e-12) return R;
  const Vector3 y = -up.normalized();
  Vector3 z = R.col(2) - R.col(2).dot(y) * y;
  if (z.norm() < 1e-6) {
    // Camera looking straight up or down: the camera's y axis made horizontal
    // stands in for the forward axis.
    z = R.col(1) - R.col(1).dot(y) * y;
  }
  z.normalize();
  const Vector3 x = y.cross(z);
  Matrix3 A;
  A.col(0) = x;
  A.col(1) = y;
  A.col(2) = z;
  return A;
}

MotionParams DecomposeMotion(const Rigid3& world_from_cam_ref, const Rigid3& world_from_cam,
                             MotionModel model, const Vector3& up) {
  const Matrix3 A = MotionFrame(world_from_cam_ref, model, up);
  const Matrix3 Rw = world_from_cam.RotationMatrix() * world_from_cam_ref.RotationMatrix().transpose();
  const Matrix3 RL = A.transpose() * Rw * A;
  const Vector3 t = A.transpose() * (world_from_cam.translation - world_from_cam_ref.translation);
  const Attitude att = AttitudeFromCamFromWorld(Rigid3(RL, t));
  return {att.rx_deg, att.ry_deg, att.rz_deg, t.x(), t.y(), t.z()};
}

Rigid3 ComposeMotion(const Rigid3& world_from_cam_ref, const MotionParams& p, MotionModel model,
                     const Vector3& up) {
  const Matrix3 A = MotionFrame(world_from_cam_ref, model, up);
  const Rigid3 L = CamFromWorldFromAttitude({p.rx_deg, p.ry_deg, p.rz_deg, 0, 0, 0});
  const Matrix3 R = A * L.RotationMatrix() * A.transpose() * world_from_cam_ref.RotationMatrix();
  const Vector3 c = world_from_cam_ref.translation + A * Vector3(p.tx, p.ty, p.tz);
  return Rigid3(R, c);
}

bool WithinBounds(const MotionParams& p, const MotionBounds& b, double scale, std::string* why) {
  const double values[6] = {p.rx_deg, p.ry_deg, p.rz_deg, p.tx, p.ty, p.tz};
  const double limits[6] = {b.rx_deg, b.ry_deg, b.rz_deg, b.tx_m, b.ty_m, b.tz_m};
  static const char* kNames[6] = {"dRx", "dRy", "dRz", "dTx", "dTy", "dTz"};
  static const char* kUnits[6] = {"deg", "deg", "deg", "m", "m", "m"};
  for (int i = 0; i < 6; ++i) {
    if (!(std::abs(values[i]) <= limits[i] * scale)) {  // NaN fails too
      if (why) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%s %.3g %s > %.3g", kNames[i], values[i], kUnits[i],
                      limits[i] * scale);
        *why = buf;
      }
      return false;
    }
  }
  return true;
}

}  // namespace ulysse
