#include "core/features/chain_detector.h"

#include <cmath>

#include "core/features/detector_util.h"
#include "core/features/edge_chains.h"
#include "core/features/edge_points.h"
#include "core/features/polyline_fit.h"

namespace ulysse {
namespace {

class ChainDetector : public SegmentDetector {
 public:
  explicit ChainDetector(const DetectorOptions& options) : options_(options) {}

  std::vector<Segment> Detect(const cv::Mat& image) const override {
    std::vector<Segment> segments;
    const cv::Mat gray = ToGray(image);
    if (gray.empty() || gray.rows < 3 || gray.cols < 3) return segments;
    EdgePoints points;
    if (!DetectEdgePoints(gray, options_, &points)) return segments;
    // A curve shorter than the shortest wanted segment cannot give one.
    const int min_pixels = std::max(2, static_cast<int>(std::floor(options_.min_length_px)));
    const auto curves = ChainEdgePixels(points.edges, min_pixels);
    std::vector<Vector2> subpixel;
    for (const auto& curve : curves) {
      subpixel.clear();
      for (const auto& q : curve) subpixel.push_back(SubpixelEdgePoint(points, q.x, q.y));
      const bool closed = curve.size() > 3 && std::abs(curve.front().x - curve.back().x) <= 1 &&
                          std::abs(curve.front().y - curve.back().y) <= 1;
      const auto pieces = SplitAndMerge(&subpixel, options_.split_tolerance_px, closed);
      for (const auto& [first, last] : pieces) {
        if (last - first + 1 < min_pixels / 2 + 2) continue;  // too few pixels to be long enough
        segments.push_back(FitSegment(subpixel, first, last, kInlierPx));
      }
    }
    FinishSegments(gray, options_.min_length_px, &segments);
    return segments;
  }

 private:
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
