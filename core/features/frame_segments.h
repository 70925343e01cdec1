#pragma once
// The tracker's segments of one frame: detected, their gradients measured in
// the image, and their endpoints undistorted to ideal pixels when the lens has
// distortion. The Localizer and bench_tracker detect through this one function.
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/detection_mask.h"
#include "core/features/detector.h"
#include "core/geometry/camera.h"

namespace ulysse {

// `scratch` as for SegmentDetector::DetectInto; *segments is replaced.
// `mask`: only there (SegmentDetector::DetectInMaskInto); null: the whole image.
void DetectFrameSegments(const SegmentDetector& detector, const Camera& camera, const cv::Mat& gray,
                         DetectionScratch* scratch, std::vector<Segment>* segments,
                         const DetectionMask* mask = nullptr);

}  // namespace ulysse
