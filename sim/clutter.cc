#include "sim/clutter.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace ulysse::sim {

void AddBox(SiteModel* scene, const Vector3& center, const Vector3& size, double yaw_deg) {
  const Matrix3 R = AxisAngle(Vector3::UnitY(), Deg2Rad(yaw_deg));
  const int base = static_cast<int>(scene->vertices.size());
  auto index = [base](int i, int j, int k) { return base + i * 4 + j * 2 + k; };
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      for (int k = 0; k < 2; ++k) {
        const Vector3 local((i - 0.5) * size.x(), (j - 0.5) * size.y(), (k - 0.5) * size.z());
        scene->vertices.push_back(center + R * local);
      }
    }
  }
  // Each face: the corners with one coordinate fixed, wound outwards.
  const int quads[6][4] = {
      {index(0, 0, 0), index(0, 0, 1), index(0, 1, 1), index(0, 1, 0)},  // -x
      {index(1, 0, 0), index(1, 1, 0), index(1, 1, 1), index(1, 0, 1)},  // +x
      {index(0, 0, 0), index(1, 0, 0), index(1, 0, 1), index(0, 0, 1)},  // -y
      {index(0, 1, 0), index(0, 1, 1), index(1, 1, 1), index(1, 1, 0)},  // +y
      {index(0, 0, 0), index(0, 1, 0), index(1, 1, 0), index(1, 0, 0)},  // -z
      {index(0, 0, 1), index(1, 0, 1), index(1, 1, 1), index(0, 1, 1)},  // +z
  };
  const Vector3 axes[6] = {-Vector3::UnitX(), Vector3::UnitX(), -Vector3::UnitY(),
                           Vector3::UnitY(),  -Vector3::UnitZ(), Vector3::UnitZ()};
  for (int f = 0; f < 6; ++f) {
    ModelFace face;
    face.vertices.assign(quads[f], quads[f] + 4);
    face.normal = R * axes[f];
    scene->faces.push_back(std::move(face));
  }
}

int AddClutter(SiteModel* scene, const std::vector<ClutterRegion>& regions, double density,
               std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ULL + 0xc1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int added = 0;
  for (const ClutterRegion& region : regions) {
    const double expected = std::max(0.0, density * region.count);
    int n = static_cast<int>(std::floor(expected));
    if (unit(rng) < expected - n) ++n;
    const Vector3 extent = (region.max - region.min).cwiseMax(Vector3::Constant(1e-3));
    for (int k = 0; k < n; ++k) {
      Vector3 size;
      for (int a = 0; a < 3; ++a) {
        const double s = region.min_size + (region.max_size - region.min_size) * unit(rng);
        size[a] = std::min(s, extent[a]);
      }
      Vector3 center;
      for (int a = 0; a < 3; ++a) {
        center[a] = region.min[a] + size[a] / 2 + (extent[a] - size[a]) * unit(rng);
      }
      if (region.on_floor) center.y() = region.min.y() + size.y() / 2;
      const double yaw = region.max_yaw_deg * (2 * unit(rng) - 1);
      AddBox(scene, center, size, yaw);
      ++added;
    }
  }
  return added;
}

}  // namespace ulysse::sim
