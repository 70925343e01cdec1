#pragma once
// Repetition in a model: shifts T such that many edges land on another edge
// of the same direction and length (a row of identical cabinets, pillars at
// a constant spacing). A camera displaced by T then sees almost the same
// image, so the tracker checks the poses one period away before it trusts a
// pose (core/tracking/integrity.h).
#include <vector>

#include "core/scene/site_model.h"

namespace ulysse {

struct StructurePeriod {
  Vector3 shift = Vector3::Zero();  // world frame, metres (one sign of +-T)
  int support = 0;                  // edges that have a twin at +-shift
  double fraction = 0;              // support / edges
};

struct StructurePeriodOptions {
  bool horizontal_only = true;       // planar motion: only shifts orthogonal to `up`
  Vector3 up = Vector3::UnitY();
  double min_shift_m = 0.3;          // shorter shifts are the thickness of a panel, not a period
  double max_shift_m = 20;
  double tolerance_m = 0.03;         // endpoints (and the shift's bins) this close coincide
  double min_fraction = 0.12;        // of the edges, with at least min_support...
  int min_support = 6;
  int max_periods = 6;               // strongest first
};

// Periods, strongest first; none for a model without repetition. O(pairs of
// edges of the same direction and length).
std::vector<StructurePeriod> FindStructurePeriods(const SiteModel& model,
                                                  const StructurePeriodOptions& options = {});

}  // namespace ulysse
