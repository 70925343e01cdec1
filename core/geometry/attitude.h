#pragma once
// The paper's attitude parameters: the pose of the model in the camera frame.
//
// Convention (docs/formats.md): with cam_from_world = [R | t],
//   R = Rx(rx) * Ry(ry) * Rz(rz)   (rotations about the camera's x, y, z axes,
//                                   angles in degrees; a model point is turned
//                                   about z first, then y, then x)
//   (tx, ty, tz) = t               (metres: the model origin in the camera frame)
// With a level camera (x right, y down, z forward) in a world whose up axis is
// +y, rx is 180 and ry is the heading: the planar motion of the paper moves ry,
// tx and tz.
#include "core/geometry/rigid3.h"

namespace ulysse {

struct Attitude {
  double rx_deg = 0, ry_deg = 0, rz_deg = 0;
  double tx = 0, ty = 0, tz = 0;
};

Attitude AttitudeFromCamFromWorld(const Rigid3& cam_from_world);
Rigid3 CamFromWorldFromAttitude(const Attitude& attitude);

}  // namespace ulysse
