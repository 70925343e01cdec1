#include "core/features/frame_segments.h"

namespace ulysse {

void DetectFrameSegments(const SegmentDetector& detector, const Camera& camera, const cv::Mat& gray,
                         DetectionScratch* scratch, std::vector<Segment>* segments, const DetectionMask* mask) {
  // Gradients are measured by every detector.
  if (mask) {
    detector.DetectInMaskInto(gray, *mask, scratch, segments);
  } else {
    detector.DetectInto(gray, scratch, segments);
  }
  if (!camera.HasDistortion()) return;
  for (Segment& s : *segments) {
    s.p1 = camera.Undistort(s.p1);
    s.p2 = camera.Undistort(s.p2);
    UpdateGeometry(&s);
  }
}

}  // namespace ulysse
