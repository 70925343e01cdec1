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
  // Default chosen by bench/detectors on teabox-blender (49 frames 640x480, one
  // core, default options; median ms/frame, segments/frame, recall of the 441
  // visible model edge pieces):
  //   chain 1.26 ms, 91.6, 0.828 | chain/deriche 59.9 ms, 100.9, 0.832 |
  //   lsd 78.7 ms, 85.7, 0.839 | edlines 1.98 ms, 99.4, 0.816 | fld 1.56 ms, 101.5, 0.798
  // chain is the fastest and its recall is within 0.011 of the best (lsd, 60x slower).
  std::string name = "chain";
  double min_length_px = 15.0;    // shorter segments are dropped
  // chain detector
  std::string edge_operator = "canny";  // "canny" or "deriche"
  // Hysteresis thresholds on the L2 gradient in 3x3 Sobel units (a step of h
  // gray levels gives 4h), for chain's edge points and fld's Canny. 20/50
  // rather than 40/100: the low-contrast box edges of teabox-blender need them
  // (chain recall 0.64 -> 0.83, bench/detectors).
  double canny_low = 20, canny_high = 50;
  double split_tolerance_px = 1.5;      // max distance of a chain point to its piece
  double blur_sigma = 0.7;              // Gaussian pre-smoothing before Canny (0: none)
  double deriche_alpha = 1.0;           // Deriche derivative filter (ximgproc GradientDeriche*)
  double deriche_omega = 1.0;
};

struct DetectionScratch;  // detection_scratch.h
class DetectionMask;      // detection_mask.h

class SegmentDetector {
 public:
  virtual ~SegmentDetector() = default;
  // `gray` is CV_8UC1. Never throws on image content; an empty or wrong-type
  // image gives no segments.
  virtual std::vector<Segment> Detect(const cv::Mat& gray) const = 0;
  // The same segments into *segments (replaced), in the buffers of *scratch,
  // which the caller keeps for its next image: "chain" with Canny edges then
  // allocates no image-sized memory once the scratch has seen an image of
  // that size. The OpenCV detectors (and Deriche gradients) still allocate
  // inside OpenCV. A scratch serves one call at a time.
  virtual void DetectInto(const cv::Mat& gray, DetectionScratch* scratch, std::vector<Segment>* segments) const;
  // The segments whose edge pixels lie in `mask`'s regions (a mask of the
  // image's size; another size: the whole image), as DetectInto. Only
  // "chain" with Canny edges restricts its work to the mask (SupportsMask);
  // the others detect in the whole image.
  virtual void DetectInMaskInto(const cv::Mat& gray, const DetectionMask& mask, DetectionScratch* scratch,
                                std::vector<Segment>* segments) const;
  virtual bool SupportsMask() const { return false; }
};

// Names accepted by MakeDetector.
std::vector<std::string> DetectorNames();
// nullptr with *error set for an unknown name.
std::unique_ptr<SegmentDetector> MakeDetector(const DetectorOptions& options, std::string* error);

// Fills gradient_angle/magnitude of each segment from the image at its middle.
void MeasureGradients(const cv::Mat& gray, std::vector<Segment>* segments);

}  // namespace ulysse
