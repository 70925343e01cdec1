#pragma once
// Chaining of 8-connected edge pixels into ordered curves, broken at junctions.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace ulysse {

// Curves as one list of points: curve k is points[starts[k]] up to
// points[starts[k + 1]] (excluded), or to the end for the last one. One flat
// list instead of a vector per curve: its buffers are reused from frame to frame.
struct EdgeCurves {
  std::vector<cv::Point> points;
  std::vector<int> starts;
  int size() const { return static_cast<int>(starts.size()); }
  int begin(int k) const { return starts[k]; }
  int end(int k) const { return k + 1 < size() ? starts[k + 1] : static_cast<int>(points.size()); }
};

// Work buffers of ChainEdgePixels, kept by the caller from one image to the next.
struct ChainScratch {
  std::vector<uint8_t> state;  // (rows + 2) x (cols + 2) pixel states
  std::vector<int> pixels, junctions, forward, backward;
  std::vector<cv::Rect> regions;  // by x, for the scan
};

// `edges` is CV_8UC1, non-zero on edge pixels. Each curve is a list of
// successive 8-neighbours. A junction (a pixel where three or more branches
// meet, by the crossing number of its 8-neighbourhood) and its edge neighbours
// belong to no curve, so branches end there. Curves shorter than min_pixels are
// dropped. Closed contours come out as one curve starting anywhere on them.
// `regions` (disjoint; null: the whole image): where `edges` may be non-zero;
// only they are scanned, and the curves are the same.
void ChainEdgePixels(const cv::Mat& edges, int min_pixels, ChainScratch* scratch, EdgeCurves* curves,
                     const std::vector<cv::Rect>* regions = nullptr);

}  // namespace ulysse
