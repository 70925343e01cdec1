#pragma once
// Clutter that is not in the model: random boxes (crates, bins, posters)
// added to the rendered scene only, so the tracker meets edges it cannot
// explain, as in a real plant.
#include <cstdint>
#include <vector>

#include "core/scene/site_model.h"

namespace ulysse::sim {

// An axis-aligned volume where clutter may go. Each item is a box inside it,
// with sides drawn in [min_size, max_size] (clamped to the region); with
// `on_floor` it stands on the region's bottom (else anywhere in it: a thin
// region along a wall gives posters), turned by up to max_yaw_deg about +y.
struct ClutterRegion {
  Vector3 min = Vector3::Zero(), max = Vector3::Zero();
  double count = 2;  // items at density 1 (a fraction is a probability)
  double min_size = 0.15, max_size = 0.6;
  bool on_floor = true;
  double max_yaw_deg = 20;
};

// A closed box as 6 faces (outward normals) appended to `scene` (no edges:
// rendering needs faces only).
void AddBox(SiteModel* scene, const Vector3& center, const Vector3& size, double yaw_deg = 0);

// Appends density * count boxes per region (rounded at random); returns how
// many. Deterministic in `seed`.
int AddClutter(SiteModel* scene, const std::vector<ClutterRegion>& regions, double density,
               std::uint64_t seed);

}  // namespace ulysse::sim
