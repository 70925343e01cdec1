#pragma once
// Chaining of 8-connected edge pixels into ordered curves, broken at junctions.
#include <vector>

#include <opencv2/core.hpp>

namespace ulysse {

// `edges` is CV_8UC1, non-zero on edge pixels. Each returned curve is a list of
// successive 8-neighbours. A junction (a pixel where three or more branches
// meet, by the crossing number of its 8-neighbourhood) and its edge neighbours
// belong to no curve, so branches end there. Curves shorter than min_pixels are
// dropped. Closed contours come out as one curve starting anywhere on them.
std::vector<std::vector<cv::Point>> ChainEdgePixels(const cv::Mat& edges, int min_pixels);

}  // namespace ulysse
