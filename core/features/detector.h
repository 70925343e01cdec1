#pragma once
// Segment detectors chosen by name: "chain" (the paper's edge points, chaining,
// split-and-merge), "lsd", "edlines", "fld".
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/segment.h"

namespace ulysse {

struct DetectorOptions {
  std::string name = "fld";       // default chosen by bench/detectors (see docs)
  double min_length_px = 15.0;    // shorter segments are dropped
  // chain detector
  std::string edge_operator = "canny";  // "canny" or "deriche"
  double canny_low = 40, canny_high = 100;
  double split_tolerance_px = 1.5;      // max distance of a chain point to its piece
  double blur_sigma = 1.0;              // Gaussian pre-smoothing before Canny (0: none)
  double deriche_alpha = 1.0;           // Deriche derivative filter (ximgproc GradientDeriche*)
  double deriche_omega = 1.0;
};

class SegmentDetector {
 public:
  virtual ~SegmentDetector() = default;
  // `gray` is CV_8UC1. Never throws on image content; an empty or wrong-type
  // image gives no segments.
  virtual std::vector<Segment> Detect(const cv::Mat& gray) const = 0;
};

// Names accepted by MakeDetector.
std::vector<std::string> DetectorNames();
// nullptr with *error set for an unknown name.
std::unique_ptr<SegmentDetector> MakeDetector(const DetectorOptions& options, std::string* error);

// Fills gradient_angle/magnitude of each segment from the image at its middle.
void MeasureGradients(const cv::Mat& gray, std::vector<Segment>* segments);

}  // namespace ulysse
