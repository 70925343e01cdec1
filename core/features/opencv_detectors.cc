#include "core/features/opencv_detectors.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_drawing.hpp>
#include <opencv2/ximgproc/fast_line_detector.hpp>

#include "core/features/detector_util.h"

namespace ulysse {
namespace {

std::vector<Segment> FromVec4f(const std::vector<cv::Vec4f>& lines) {
  std::vector<Segment> segments;
  segments.reserve(lines.size());
  for (const auto& l : lines) segments.push_back(MakeSegment(Vector2(l[0], l[1]), Vector2(l[2], l[3])));
  return segments;
}

// The OpenCV objects keep per-call state, so each Detect makes its own: Detect
// stays const and thread-safe, and construction costs microseconds.
class OpenCvDetector : public SegmentDetector {
 public:
  enum class Kind { kLsd, kEdLines, kFld };
  OpenCvDetector(Kind kind, const DetectorOptions& options) : kind_(kind), options_(options) {}

  std::vector<Segment> Detect(const cv::Mat& image) const override {
    std::vector<Segment> segments;
    const cv::Mat gray = ToGray(image);
    // The OpenCV detectors assert on degenerate sizes; such images hold no segment anyway.
    if (gray.empty() || gray.rows < 3 || gray.cols < 3) return segments;
    std::vector<cv::Vec4f> lines;
    try {
      switch (kind_) {
        case Kind::kLsd: {
          auto lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
          lsd->detect(gray, lines);
          break;
        }
        case Kind::kEdLines: {
          auto ed = cv::ximgproc::createEdgeDrawing();
          cv::ximgproc::EdgeDrawing::Params params;
          params.MinLineLength = std::max(2, static_cast<int>(std::floor(options_.min_length_px)));
          ed->setParams(params);
          ed->detectEdges(gray);
          ed->detectLines(lines);
          break;
        }
        case Kind::kFld: {
          auto fld = cv::ximgproc::createFastLineDetector(
              std::max(2, static_cast<int>(std::floor(options_.min_length_px))), 1.414213562f,
              options_.canny_low, options_.canny_high, 3, /*do_merge=*/false);
          fld->detect(gray, lines);
          break;
        }
      }
    } catch (const cv::Exception&) {
      return segments;  // per-frame work never throws: no segments from this image
    }
    segments = FromVec4f(lines);
    FinishSegments(gray, options_.min_length_px, &segments);
    return segments;
  }

 private:
  Kind kind_;
  DetectorOptions options_;
};

}  // namespace

std::unique_ptr<SegmentDetector> MakeLsdDetector(const DetectorOptions& options) {
  return std::make_unique<OpenCvDetector>(OpenCvDetector::Kind::kLsd, options);
}
std::unique_ptr<SegmentDetector> MakeEdLinesDetector(const DetectorOptions& options) {
  return std::make_unique<OpenCvDetector>(OpenCvDetector::Kind::kEdLines, options);
}
std::unique_ptr<SegmentDetector> MakeFldDetector(const DetectorOptions& options) {
  return std::make_unique<OpenCvDetector>(OpenCvDetector::Kind::kFld, options);
}

bool LsdAvailable(std::string* why) {
  static std::once_flag once;
  static bool available = false;
  static std::string reason;
  std::call_once(once, [] {
    try {
      cv::Mat probe(16, 16, CV_8UC1, cv::Scalar(0));
      probe.colRange(8, 16).setTo(cv::Scalar(200));
      std::vector<cv::Vec4f> lines;
      cv::createLineSegmentDetector(cv::LSD_REFINE_STD)->detect(probe, lines);
      available = true;
    } catch (const cv::Exception& e) {
      reason = e.what();
    }
  });
  if (!available && why) *why = reason;
  return available;
}

}  // namespace ulysse
