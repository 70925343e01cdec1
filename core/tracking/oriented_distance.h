#pragma once
// A cheap score of a pose against one image: how much of the model's
// projected length lies near an image segment of the same orientation. The
// segments are drawn into one image per orientation bin, each turned into a
// distance transform once per frame; scoring a pose then costs a lookup per
// sample along the projected edges. Global localization ranks thousands of
// hypotheses with it before refining the best by M4.
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/segment.h"
#include "core/geometry/camera.h"
#include "core/scene/site_model.h"
#include "core/scene/visibility.h"

namespace ulysse {

class OrientedDistance {
 public:
  // `segments` in ideal pixels; `bins` orientations over 180 degrees.
  OrientedDistance(const std::vector<Segment>& segments, int width, int height, int bins = 8);

  // Distance (px, capped) from p to the nearest segment of orientation near
  // `angle_rad` (the line's, modulo pi).
  float Distance(const Vector2& p, double angle_rad) const;

  struct Score {
    double explained = 0;   // projected length (px) within `tolerance_px` of a like segment, weighted by closeness
    double projected = 0;   // projected length considered (pieces >= min_length_px)
    double fraction() const { return projected > 0 ? explained / projected : 0.0; }
  };
  Score ScorePose(const std::vector<VisibleEdge>& visible, double tolerance_px = 4.0, double step_px = 6.0,
                  double min_length_px = 15.0) const;

 private:
  int width_, height_, bins_;
  std::vector<cv::Mat> distance_;  // CV_32F per bin
};

}  // namespace ulysse
