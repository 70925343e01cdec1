#pragma once
// M2: Lowe's iterative pose from N >= 3 line matches. Least squares (Ceres) on
// the paper's error: the pixel distance of each projected model endpoint to the
// support line of its segment. SE(3) update on a manifold.
#include <string>
#include <vector>

#include "core/estimators/line_match.h"

namespace ulysse {

enum class RobustLoss { kNone, kHuber, kCauchy };

struct LinePoseOptions {
  // Iteration cap. The tracker (M4) runs batches of 5 from a given pose.
  int max_iterations = 50;
  double function_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale_px = 2.0;      // where the robust loss starts to bend
  bool analytic_derivatives = true;  // false: Ceres automatic differentiation
  // Planar motion: only the rotation about `up` (world frame) and the
  // translation orthogonal to it vary; the rest stays at the initial pose.
  bool planar = false;
  Vector3 up = Vector3::UnitY();
  bool compute_covariance = true;
};

struct LinePoseSummary {
  Rigid3 cam_from_world;
  // Covariance of world_from_cam, ROS order (x, y, z, rotation about x, y, z;
  // world-frame perturbations), scaled by the residual variance. Zero when not
  // computed or rank deficient (covariance_valid false).
  Matrix6 covariance = Matrix6::Zero();
  bool covariance_valid = false;
  std::vector<double> residuals_px;  // per match: mean of its two endpoint distances
  double mean_error_px = 0;          // mean of residuals_px: the paper's figure of merit
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
  bool converged = false;
  std::string message;  // Ceres' termination message, or why nothing ran
};

LinePoseSummary EstimateLinePose(const std::vector<LineMatch>& matches, const Camera& camera,
                                 const Rigid3& initial_cam_from_world,
                                 const LinePoseOptions& options = {});

}  // namespace ulysse
