#pragma once
// Canny's non-maximum suppression and hysteresis on given derivatives, with
// the L2 gradient magnitude: the same edge pixels as cv::Canny(dx, dy, edges,
// low, high, true), but in buffers the caller keeps from one image to the
// next. cv::Canny allocates an image-sized map and stack on every call, and a
// process that frees and allocates such blocks per frame pays their page
// faults again each time.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace ulysse {

struct CannyScratch {
  std::vector<int> magnitude;  // three rows of squared magnitudes (a ring), with a zero border
  std::vector<uint8_t> map;    // (rows + 2) x (cols + 2): 0 maybe edge, 1 not an edge, 2 edge
  std::vector<int> stack;      // map indices of edge pixels whose neighbours are still to visit
};

// `dx`, `dy`: CV_16SC1 of one size (at least 1x1). Thresholds on the gradient
// magnitude, as cv::Canny's. `edges` becomes CV_8UC1 of that size, 255 on
// edge pixels (its buffer is reused when it has that size already).
// `regions` (disjoint rectangles inside the image; null: the whole image):
// only their pixels can be edges, and the derivatives need to be right only
// there and one pixel around (the suppression looks at the neighbours). An
// edge pixel found inside a region is one the whole image's Canny finds,
// unless the chain of weak pixels linking it to a strong one leaves the
// regions.
void CannyFromDerivatives(const cv::Mat& dx, const cv::Mat& dy, double low_threshold, double high_threshold,
                          CannyScratch* scratch, cv::Mat* edges, const std::vector<cv::Rect>* regions = nullptr);

}  // namespace ulysse
