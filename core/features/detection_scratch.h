#pragma once
// The buffers of one segment detection (edge map, derivatives, chains,
// sub-pixel points, pieces), kept from one image to the next so that a
// steady stream of same-size images allocates no image-sized memory: a
// process that frees and allocates such blocks per frame pays their page
// faults again each time, unless glibc happens to keep them in its heap
// (KeepLargeBuffersInHeap, or a heap already large).
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/edge_chains.h"
#include "core/features/edge_points.h"
#include "core/features/polyline_fit.h"

namespace ulysse {

// One detection at a time: a scratch is not shared between threads. A copy
// starts empty, so that two owners never write into one buffer (cv::Mat
// copies share their pixels).
struct DetectionScratch {
  DetectionScratch() = default;
  DetectionScratch(const DetectionScratch&) {}
  DetectionScratch& operator=(const DetectionScratch&) { return *this; }
  DetectionScratch(DetectionScratch&&) = default;
  DetectionScratch& operator=(DetectionScratch&&) = default;

  cv::Mat gray;  // a colour input converted
  EdgePointBuffers edge_buffers;
  EdgePoints points;
  ChainScratch chains;
  EdgeCurves curves;
  std::vector<Vector2> subpixel;  // of the curve being split
  SplitScratch split;
  std::vector<std::pair<int, int>> pieces;
};

}  // namespace ulysse
