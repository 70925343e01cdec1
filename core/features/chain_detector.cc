#include "core/features/chain_detector.h"

#include <cmath>

#include "core/features/detection_mask.h"
#include "core/features/detection_scratch.h"
#include "core/features/detector_util.h"

namespace ulysse {
namespace {

class ChainDetector : public SegmentDetector {
 public:
  explicit ChainDetector(const DetectorOptions& options) : options_(options) {}

  std::vector<Segment> Detect(const cv::Mat& image) const override {
    DetectionScratch scratch;
    std::vector<Segment> segments;
    DetectInto(image, &scratch, &segments);
    return segments;
  }

  void DetectInto(const cv::Mat& image, DetectionScratch* scratch, std::vector<Segment>* segments) const override {
    DetectWithin(image, nullptr, scratch, segments);
  }

  void DetectInMaskInto(const cv::Mat& image, const DetectionMask& mask, DetectionScratch* scratch,
                        std::vector<Segment>* segments) const override {
    DetectWithin(image, &mask, scratch, segments);
  }

  bool SupportsMask() const override { return options_.edge_operator == "canny"; }

 private:
  void DetectWithin(const cv::Mat& image, const DetectionMask* mask, DetectionScratch* scratch,
                    std::vector<Segment>* segments) const {
    segments->clear();
    const cv::Mat gray = ToGray(image, &scratch->gray);
    if (gray.empty() || gray.rows < 3 || gray.cols < 3) return;
    EdgePoints& points = scratch->points;
    if (!DetectEdgePoints(gray, options_, &scratch->edge_buffers, &points, mask)) return;
    // A curve shorter than the shortest wanted segment cannot give one.
    const int min_pixels = std::max(2, static_cast<int>(std::floor(options_.min_length_px)));
    const EdgeCurves& curves = scratch->curves;
    const bool masked = mask && mask->width() == gray.cols && mask->height() == gray.rows &&
                        options_.edge_operator == "canny";
    ChainEdgePixels(points.edges, min_pixels, &scratch->chains, &scratch->curves,
                    masked ? &mask->regions() : nullptr);
    std::vector<Vector2>& subpixel = scratch->subpixel;
    for (int k = 0; k < curves.size(); ++k) {
      const int begin = curves.begin(k), end = curves.end(k);
      subpixel.clear();
      for (int i = begin; i < end; ++i) {
        subpixel.push_back(SubpixelEdgePoint(points, curves.points[i].x, curves.points[i].y));
      }
      const cv::Point& front = curves.points[begin];
      const cv::Point& back = curves.points[end - 1];
      const bool closed = end - begin > 3 && std::abs(front.x - back.x) <= 1 && std::abs(front.y - back.y) <= 1;
      SplitAndMerge(&subpixel, options_.split_tolerance_px, closed, &scratch->split, &scratch->pieces);
      for (const auto& [first, last] : scratch->pieces) {
        if (last - first + 1 < min_pixels / 2 + 2) continue;  // too few pixels to be long enough
        segments->push_back(FitSegment(subpixel, first, last, kInlierPx));
      }
    }
    FinishSegments(gray, options_.min_length_px, segments);
  }

  // Refit only on points this close to the first fit: corners are rounded by
  // the edge operator over a pixel or two.
  static constexpr double kInlierPx = 1.0;
  DetectorOptions options_;
};

}  // namespace

std::unique_ptr<SegmentDetector> MakeChainDetector(const DetectorOptions& options, std::string* error) {
  if (options.edge_operator != "canny" && options.edge_operator != "deriche") {
    if (error) *error = "unknown edge operator '" + options.edge_operator + "' (expected canny or deriche)";
    return nullptr;
  }
  return std::make_unique<ChainDetector>(options);
}

}  // namespace ulysse
