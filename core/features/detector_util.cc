#include "core/features/detector_util.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/features/detector.h"

namespace ulysse {

cv::Mat ToGray(const cv::Mat& image, cv::Mat* converted) {
  if (image.empty() || image.dims != 2) return {};
  if (image.type() == CV_8UC1) return image;
  if (image.type() == CV_8UC3) {
    cv::Mat gray;
    cv::cvtColor(image, converted ? *converted : gray, cv::COLOR_BGR2GRAY);
    return converted ? *converted : gray;
  }
  return {};
}

Segment MakeSegment(const Vector2& p1, const Vector2& p2) {
  Segment s;
  s.p1 = p1;
  s.p2 = p2;
  UpdateGeometry(&s);
  return s;
}

void FinishSegments(const cv::Mat& gray, double min_length_px, std::vector<Segment>* segments) {
  std::erase_if(*segments, [&](const Segment& s) {
    return !(std::isfinite(s.length) && s.p1.allFinite() && s.p2.allFinite()) ||
           s.length < min_length_px;
  });
  MeasureGradients(gray, segments);
}

}  // namespace ulysse
