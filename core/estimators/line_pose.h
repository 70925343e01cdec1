#pragma once
// M2: Lowe's iterative pose from N >= 3 line matches. Least squares (Ceres) on
// the paper's error: the pixel distance of each projected model endpoint to the
// support line of its segment. SE(3) update on a manifold.
#include <optional>
#include <string>
#include <vector>

#include "core/estimators/line_match.h"

namespace ulysse {

enum class RobustLoss { kNone, kHuber, kCauchy };

// What the pose is believed to be before the image is seen (the odometry's
// prediction): a mean and a covariance of world_from_cam in the covariance's
// convention below (ROS order, world-frame perturbations). M2 adds it to the
// image's error, so that a direction the image does not constrain follows the
// prediction instead of sliding to whatever fits.
struct PosePrior {
  Rigid3 world_from_cam;
  Matrix6 covariance = Matrix6::Identity();
  // The image residuals' noise (px) the prior is weighed against: a prior
  // 1 sigma off costs as much as one residual this large.
  double pixel_sigma = 1.0;
};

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
  // Optional prior; only its planar part is used with `planar`.
  std::optional<PosePrior> prior;
};

struct LinePoseSummary {
  Rigid3 cam_from_world;
  // Covariance of world_from_cam, ROS order (x, y, z, rotation about x, y, z;
  // world-frame perturbations), scaled by the residual variance. Zero when not
  // computed or rank deficient (covariance_valid false).
  Matrix6 covariance = Matrix6::Zero();
  bool covariance_valid = false;
  // The image's own covariance for residuals of 1 px (not scaled by the fit,
  // no prior): how well the matched edges constrain the pose. Valid with
  // covariance_valid.
  Matrix6 covariance_unit_px = Matrix6::Zero();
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

// How far the pose moves without each match: for a fit `cam_from_world` of
// `matches` (its gradient zero; the prior, if any, is not counted), the pose
// fitted without match i, by one Gauss-Newton step, as a world-frame
// perturbation of world_from_cam (ROS order: position, then rotation vector):
// (H - J_i^T J_i)^-1 J_i^T r_i. Exact for a linear problem; cheap (one small
// solve per match), so it can pick the matches worth refitting without. NaN
// where the pose is not determined without the match.
std::vector<Vector6> LeaveOneOutShifts(const std::vector<LineMatch>& matches, const Camera& camera,
                                       const Rigid3& cam_from_world, const LinePoseOptions& options = {});

}  // namespace ulysse
