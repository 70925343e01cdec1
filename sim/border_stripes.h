#pragma once
// Painted stripes just inside the borders of the model's faces (safety tape
// round a door, a printed frame on a box): rendered only, so the image holds
// straight lines a few pixels inside a face, parallel to its border edge,
// that are not model edges. The tracker must match the border, not the paint.
#include "core/scene/site_model.h"

namespace ulysse::sim {

struct BorderStripes {
  double inset_m = 0;     // from the border to the stripe's near side; 0 = none
  double width_m = 0.02;  // across the stripe
};

// For every face of `model` and every border edge of it long enough to hold
// the stripe, appends a thin quad lying on the face (both of its sides,
// lifted 1 mm off it so that it wins the z-buffer) to `scene`. Faces that are
// too small for inset + width on every side get none. Returns the quads added.
int AddBorderStripes(SiteModel* scene, const SiteModel& model, const BorderStripes& stripes);

}  // namespace ulysse::sim
