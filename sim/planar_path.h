#pragma once
// The robot of the synthetic runs: a base moving on the floor (x, z, heading)
// carrying a camera at a fixed height and tilt.
//
// Heading convention (the same angle as Attitude::ry_deg for a level camera):
// at heading h the camera looks along (sin h, 0, -cos h) in the world (+y up),
// so heading 0 looks along -z and the camera's x axis is world +x.
#include <vector>

#include "core/geometry/rigid3.h"

namespace ulysse::sim {

struct FloorPose {
  double x = 0, z = 0;       // metres on the floor (y = 0)
  double heading_deg = 0;
};

struct CameraMount {
  double height_m = 1.2;  // optical centre above the floor
  double tilt_deg = 0;    // > 0 looks down
};

// world_from_base: a rotation about +y by -heading, then (x, 0, z).
Rigid3 WorldFromBase(const FloorPose& pose);
// base_from_cam of the mount: the camera at (0, height, 0), level then tilted.
Rigid3 BaseFromCam(const CameraMount& mount);
// world_from_cam = WorldFromBase(pose) * BaseFromCam(mount).
Rigid3 WorldFromCam(const FloorPose& pose, const CameraMount& mount);

// `frames` poses `step_m` apart along the polyline of `waypoints` (headings
// interpolated linearly along each leg). A path shorter than the run is
// travelled back and forth (the robot reverses at its ends). `step_m` > 0.
// Throws ulysse::Error with no waypoint or a path of zero length and frames > 1.
std::vector<FloorPose> SamplePath(const std::vector<FloorPose>& waypoints, int frames, double step_m);

}  // namespace ulysse::sim
