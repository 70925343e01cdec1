#pragma once
// Drawing for operators and reports: the model projected at a pose, segments,
// matches and text, over the camera image (like the paper's figure 7).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/features/segment.h"
#include "core/geometry/attitude.h"
#include "core/geometry/camera.h"
#include "core/scene/site_model.h"

namespace ulysse {

namespace colors {
inline const cv::Scalar kModel{0, 200, 255};     // orange-yellow: projected model edges
inline const cv::Scalar kSegment{80, 80, 255};   // red: detected segments
inline const cv::Scalar kMatched{60, 255, 60};   // green: segments matched to the model
inline const cv::Scalar kText{255, 255, 255};
}  // namespace colors

// A BGR copy of a gray or colour image (an empty image becomes black of `size`).
cv::Mat ToBgr(const cv::Mat& image, cv::Size size = {});

// A straight line of the ideal pinhole image, drawn in the real (distorted)
// image: a polyline through distorted samples.
void DrawIdealLine(cv::Mat* canvas, const Camera& camera, const Vector2& a, const Vector2& b,
                   const cv::Scalar& color, int thickness = 1);

// The visible parts of the model's edges at cam_from_world.
void DrawModel(cv::Mat* canvas, const SiteModel& model, const Camera& camera,
               const Rigid3& cam_from_world, const cv::Scalar& color = colors::kModel,
               int thickness = 1);

// Segments whose endpoints are in image pixels (as detected).
void DrawImageSegments(cv::Mat* canvas, const std::vector<Segment>& segments,
                       const cv::Scalar& color = colors::kSegment, int thickness = 1);
// Segments whose endpoints are in ideal pixels (as matched).
void DrawIdealSegments(cv::Mat* canvas, const Camera& camera, const std::vector<Segment>& segments,
                       const cv::Scalar& color = colors::kMatched, int thickness = 2);

// Lines of text in the top-left corner, on a dark band so they stay readable.
void DrawTextLines(cv::Mat* canvas, const std::vector<std::string>& lines);

// "Rx 180.1  Ry -12.3  Rz 0.4 deg   Tx 0.12  Ty 1.20  Tz 3.40 m"
std::string AttitudeText(const Attitude& attitude);

}  // namespace ulysse
