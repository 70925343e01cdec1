#pragma once
// The paper's preprocessing as one detector: edge points, chaining, split and
// merge, least-squares refit.
#include <memory>

#include "core/features/detector.h"

namespace ulysse {

// nullptr with *error set when options.edge_operator is unknown.
std::unique_ptr<SegmentDetector> MakeChainDetector(const DetectorOptions& options, std::string* error);

}  // namespace ulysse
