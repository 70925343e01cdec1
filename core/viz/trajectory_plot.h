#pragma once
// A top view of trajectories (like the paper's figure 8): ground truth,
// odometry and estimate drawn on the world plane orthogonal to `up`, with a
// metric grid and a legend.
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry/rigid3.h"

namespace ulysse {

// One named polyline of positions per series, in the colour of the same
// index; non-finite points are skipped. An 800x800 BGR image.
cv::Mat PlotTopView(const std::vector<std::pair<std::string, std::vector<Vector3>>>& series,
                    const std::vector<cv::Scalar>& colours, const Vector3& up);

// The paper's figure 8: ground truth (green), odometry (orange; already in
// the world frame) and the estimate (blue) seen from above. Empty series are
// left out of the plot and its legend.
cv::Mat PlotRunTopView(const std::vector<Vector3>& truth, const std::vector<Vector3>& odometry,
                       const std::vector<Vector3>& estimate, const Vector3& up);

}  // namespace ulysse
