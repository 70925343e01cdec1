#pragma once
// How the robot moves and carries its camera, and the odometry of one frame.
#include <optional>

#include "core/geometry/rigid3.h"
#include "core/io/sequence.h"

namespace ulysse {

struct MotionSpec {
  MotionModel model = MotionModel::kPlanar;
  Vector3 up = Vector3::UnitY();  // world up axis
  Rigid3 robot_from_cam;          // camera-in-robot transform (default identity)
};

// Odometry of one frame: none, the robot's absolute pose in the (drifting)
// odometry frame, or the robot's motion since the previous frame.
struct Odometry {
  enum class Kind { kNone, kAbsolute, kRelative };
  Kind kind = Kind::kNone;
  Rigid3 pose;  // kAbsolute: odom_from_robot; kRelative: prev_robot_from_robot
  static Odometry None() { return {}; }
  static Odometry Absolute(const Rigid3& odom_from_robot) { return {Kind::kAbsolute, odom_from_robot}; }
  static Odometry Relative(const Rigid3& prev_from_cur) { return {Kind::kRelative, prev_from_cur}; }
};

}  // namespace ulysse
