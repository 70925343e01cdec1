#pragma once
// A model edge matched to an image segment: the unit of every pose solver.
#include "core/geometry/camera.h"

namespace ulysse {

struct LineMatch {
  int edge_id = -1;
  Vector3 P1 = Vector3::Zero(), P2 = Vector3::Zero();  // model edge endpoints, world frame
  Vector2 s1 = Vector2::Zero(), s2 = Vector2::Zero();  // segment endpoints, ideal pixels
};

// Unit normal, in the camera frame, of the plane through the projection centre
// and the segment (the paper's interpretation plane).
Vector3 InterpretationPlaneNormal(const Camera& camera, const Vector2& s1, const Vector2& s2);

// Distances in ideal pixels of the two projected model endpoints to the support
// line of the segment: the paper's error. Points behind the camera give +inf.
Vector2 EndpointLineDistances(const Camera& camera, const Rigid3& cam_from_world,
                              const LineMatch& match);

}  // namespace ulysse
