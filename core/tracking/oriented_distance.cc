#include "core/tracking/oriented_distance.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace ulysse {
namespace {
constexpr float kFar = 1000.0f;

int BinOf(double angle_rad, int bins) {
  double a = std::fmod(angle_rad, M_PI);
  if (a < 0) a += M_PI;
  return std::min(bins - 1, static_cast<int>(a / M_PI * bins));
}
}  // namespace

OrientedDistance::OrientedDistance(const std::vector<Segment>& segments, int width, int height, int bins)
    : width_(width), height_(height), bins_(std::max(1, bins)) {
  std::vector<cv::Mat> masks(bins_);
  for (cv::Mat& m : masks) m = cv::Mat(height_, width_, CV_8U, cv::Scalar(255));
  for (const Segment& s : segments) {
    const double angle = std::atan2(s.p2.y() - s.p1.y(), s.p2.x() - s.p1.x());
    const int b = BinOf(angle, bins_);
    // The segment's own bin and its two neighbours: orientation is tolerant
    // by one bin either way.
    for (int d = -1; d <= 1; ++d) {
      cv::line(masks[(b + d + bins_) % bins_], cv::Point2d(s.p1.x(), s.p1.y()), cv::Point2d(s.p2.x(), s.p2.y()),
               cv::Scalar(0), 1, cv::LINE_8);
    }
  }
  distance_.resize(bins_);
  for (int b = 0; b < bins_; ++b) cv::distanceTransform(masks[b], distance_[b], cv::DIST_L2, 3);
}

float OrientedDistance::Distance(const Vector2& p, double angle_rad) const {
  const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return kFar;
  return distance_[BinOf(angle_rad, bins_)].at<float>(y, x);
}

OrientedDistance::Score OrientedDistance::ScorePose(const std::vector<VisibleEdge>& visible, double tolerance_px,
                                                    double step_px, double min_length_px) const {
  Score s;
  for (const VisibleEdge& v : visible) {
    const Vector2 d = v.p2 - v.p1;
    const double length = d.norm();
    if (length < min_length_px) continue;
    const double angle = std::atan2(d.y(), d.x());
    const int n = std::max(2, static_cast<int>(length / step_px));
    double near = 0;
    for (int i = 0; i < n; ++i) {
      const Vector2 p = v.p1 + d * ((i + 0.5) / n);
      const double dist = Distance(p, angle);
      if (dist < tolerance_px) near += 1.0 - dist / tolerance_px;
    }
    s.explained += length * near / n;
    s.projected += length;
  }
  return s;
}

}  // namespace ulysse
