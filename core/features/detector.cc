// MakeDetector: the detectors by name; the default DetectInto and DetectInMaskInto.
#include "core/features/detector.h"

#include "core/features/chain_detector.h"
#include "core/features/opencv_detectors.h"

namespace ulysse {

void SegmentDetector::DetectInto(const cv::Mat& gray, DetectionScratch*, std::vector<Segment>* segments) const {
  *segments = Detect(gray);
}

void SegmentDetector::DetectInMaskInto(const cv::Mat& gray, const DetectionMask&, DetectionScratch* scratch,
                                       std::vector<Segment>* segments) const {
  DetectInto(gray, scratch, segments);
}

std::vector<std::string> DetectorNames() { return {"chain", "lsd", "edlines", "fld"}; }

std::unique_ptr<SegmentDetector> MakeDetector(const DetectorOptions& options, std::string* error) {
  auto fail = [&](const std::string& message) -> std::unique_ptr<SegmentDetector> {
    if (error) *error = message;
    return nullptr;
  };
  if (!(options.min_length_px >= 0)) return fail("min_length_px must be >= 0");
  if (options.name == "chain") {
    if (!(options.split_tolerance_px > 0)) return fail("split_tolerance_px must be > 0");
    if (!(options.canny_low >= 0 && options.canny_high >= options.canny_low))
      return fail("canny thresholds must satisfy 0 <= low <= high");
    return MakeChainDetector(options, error);
  }
  if (options.name == "lsd") {
    std::string why;
    if (!LsdAvailable(&why)) return fail("detector 'lsd' is unavailable in this OpenCV build: " + why);
    return MakeLsdDetector(options);
  }
  if (options.name == "edlines") return MakeEdLinesDetector(options);
  if (options.name == "fld") return MakeFldDetector(options);
  return fail("unknown detector '" + options.name + "' (expected chain, lsd, edlines or fld)");
}

}  // namespace ulysse
