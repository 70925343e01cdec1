#include "core/scene/site_model.h"

namespace ulysse {

std::optional<int> SiteModel::EdgeByPoints(int i, int j) const {
  // A linear scan: models have a few hundred edges and this is not per-frame.
  for (const ModelEdge& e : edges) {
    if ((e.v1 == i && e.v2 == j) || (e.v1 == j && e.v2 == i)) return e.id;
  }
  return std::nullopt;
}

}  // namespace ulysse
