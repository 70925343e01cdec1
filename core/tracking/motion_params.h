#pragma once
// The motion between two camera poses as the paper's six attitude differences
// (dRx, dRy, dRz in degrees, dTx, dTy, dTz in metres), expressed in a frame
// attached to the reference camera:
//  - planar motion: the *level* frame of the reference camera (y = -up, z =
//    the camera's forward axis made horizontal, x = y cross z). For the
//    paper's level camera this is the camera frame itself, so dRy is the
//    heading change and (dTx, dTz) the displacement on the floor;
//  - free motion: the reference camera's own frame.
// The rotation is R_new * R_ref^T expressed in that frame, decomposed as
// Rx * Ry * Rz (the attitude convention); the translation is the camera
// centre's displacement in that frame.
#include <array>

#include "core/geometry/rigid3.h"
#include "core/io/sequence.h"
#include "core/tracking/tracker_config.h"

namespace ulysse {

struct MotionParams {
  double rx_deg = 0, ry_deg = 0, rz_deg = 0;
  double tx = 0, ty = 0, tz = 0;
  std::array<double, 6> AsArray() const { return {rx_deg, ry_deg, rz_deg, tx, ty, tz}; }
};

// The rotation world_from_frame of the frame the parameters are expressed in.
Matrix3 MotionFrame(const Rigid3& world_from_cam_ref, MotionModel model, const Vector3& up);

MotionParams DecomposeMotion(const Rigid3& world_from_cam_ref, const Rigid3& world_from_cam,
                             MotionModel model, const Vector3& up);
Rigid3 ComposeMotion(const Rigid3& world_from_cam_ref, const MotionParams& params,
                     MotionModel model, const Vector3& up);

// Whether |each parameter| <= its bound times `scale`; when not, *why says
// which ("dTy 0.31 m > 0.15").
bool WithinBounds(const MotionParams& params, const MotionBounds& bounds, double scale,
                  std::string* why = nullptr);

}  // namespace ulysse
