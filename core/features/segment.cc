#include "core/features/segment.h"

namespace ulysse {

void UpdateGeometry(Segment* segment) {
  const Vector2 d = segment->p2 - segment->p1;
  segment->length = d.norm();
  // A degenerate segment keeps a valid unit direction so callers never divide by zero.
  segment->direction = segment->length > 0 ? Vector2(d / segment->length) : Vector2(Vector2::UnitX());
}

}  // namespace ulysse
