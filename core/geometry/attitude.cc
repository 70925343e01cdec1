#include "core/geometry/attitude.h"

#include <algorithm>
#include <cmath>

namespace ulysse {

Attitude AttitudeFromCamFromWorld(const Rigid3& cam_from_world) {
  const Matrix3 R = cam_from_world.RotationMatrix();
  // R = Rx(a) Ry(b) Rz(c): R(0,2) = sin b, R(1,2) = -sin a cos b, R(2,2) = cos a cos b,
  // R(0,1) = -cos b sin c, R(0,0) = cos b cos c.
  Attitude att;
  const double sb = std::clamp(R(0, 2), -1.0, 1.0);
  const double cb = std::sqrt(std::max(0.0, 1.0 - sb * sb));
  double a, c;
  if (cb > 1e-9) {
    a = std::atan2(-R(1, 2), R(2, 2));
    c = std::atan2(-R(0, 1), R(0, 0));
  } else {  // gimbal lock: only a + c (or a - c) is defined; put it all in a.
    a = std::atan2(R(2, 1), R(1, 1));
    c = 0;
  }
  att.rx_deg = Rad2Deg(a);
  att.ry_deg = Rad2Deg(std::atan2(sb, cb));
  att.rz_deg = Rad2Deg(c);
  att.tx = cam_from_world.translation.x();
  att.ty = cam_from_world.translation.y();
  att.tz = cam_from_world.translation.z();
  return att;
}

Rigid3 CamFromWorldFromAttitude(const Attitude& att) {
  const Matrix3 R = AxisAngle(Vector3::UnitX(), Deg2Rad(att.rx_deg)) *
                    AxisAngle(Vector3::UnitY(), Deg2Rad(att.ry_deg)) *
                    AxisAngle(Vector3::UnitZ(), Deg2Rad(att.rz_deg));
  return Rigid3(R, Vector3(att.tx, att.ty, att.tz));
}

}  // namespace ulysse
