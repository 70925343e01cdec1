#include "sim/planar_path.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/base/error.h"

namespace ulysse::sim {

Rigid3 WorldFromBase(const FloorPose& pose) {
  return Rigid3(AxisAngle(Vector3::UnitY(), -Deg2Rad(pose.heading_deg)), Vector3(pose.x, 0, pose.z));
}

Rigid3 BaseFromCam(const CameraMount& mount) {
  // Level: camera x = +x, y = -y (down), z = -z (forward). Then the tilt
  // turns the optical axis towards the camera's +y (down).
  Matrix3 level;
  level << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Matrix3 tilt = AxisAngle(Vector3::UnitX(), -Deg2Rad(mount.tilt_deg));
  return Rigid3(Matrix3(level * tilt), Vector3(0, mount.height_m, 0));
}

Rigid3 WorldFromCam(const FloorPose& pose, const CameraMount& mount) {
  return WorldFromBase(pose) * BaseFromCam(mount);
}

std::vector<FloorPose> SamplePath(const std::vector<FloorPose>& waypoints, int frames, double step_m) {
  if (waypoints.empty()) throw Error("path: no waypoint");
  if (!(step_m > 0)) throw Error("path: the step must be > 0 m, got " + std::to_string(step_m));
  std::vector<double> arc{0};
  for (size_t k = 1; k < waypoints.size(); ++k) {
    arc.push_back(arc.back() + std::hypot(waypoints[k].x - waypoints[k - 1].x, waypoints[k].z - waypoints[k - 1].z));
  }
  const double length = arc.back();
  std::vector<FloorPose> out;
  if (frames > 1 && length <= 0) throw Error("path: the waypoints do not make a path of non-zero length");
  for (int f = 0; f < frames; ++f) {
    double s = f * step_m;
    if (length > 0) {  // back and forth
      s = std::fmod(s, 2 * length);
      if (s > length) s = 2 * length - s;
    }
    size_t k = 1;
    while (k + 1 < arc.size() && arc[k] < s) ++k;
    if (waypoints.size() == 1) {
      out.push_back(waypoints[0]);
      continue;
    }
    const FloorPose& a = waypoints[k - 1];
    const FloorPose& b = waypoints[k];
    const double leg = arc[k] - arc[k - 1];
    const double u = leg > 0 ? std::clamp((s - arc[k - 1]) / leg, 0.0, 1.0) : 0.0;
    out.push_back(FloorPose{a.x + u * (b.x - a.x), a.z + u * (b.z - a.z),
                            a.heading_deg + u * (b.heading_deg - a.heading_deg)});
  }
  return out;
}

}  // namespace ulysse::sim
