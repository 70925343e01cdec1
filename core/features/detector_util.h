#pragma once
// Helpers shared by all detectors: input normalisation and the common finish
// (geometry, length filter, gradients).
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/segment.h"

namespace ulysse {

// CV_8UC1 as is (no copy), CV_8UC3 (BGR) converted to gray (into *converted
// when given, a buffer the caller reuses); anything else or an empty image
// gives an empty Mat (the detectors then return no segments).
cv::Mat ToGray(const cv::Mat& image, cv::Mat* converted = nullptr);

// Segment from endpoints (geometry filled, gradients not yet).
Segment MakeSegment(const Vector2& p1, const Vector2& p2);

// Drops segments shorter than min_length_px or not finite, then measures the
// gradient of the survivors.
void FinishSegments(const cv::Mat& gray, double min_length_px, std::vector<Segment>* segments);

}  // namespace ulysse
