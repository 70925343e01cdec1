#pragma once
// What the tracker believes of the camera's pose between images: the last
// pose the image confirmed, moved by the odometry (or by constant velocity),
// and how uncertain that is. A Kalman-style filter on world_from_cam with
// covariances in M2's convention (ROS order: centre displacement, then world
// rotation vector):
//  - Predict: the odometry's motion, scaled by the odometry's calibrated
//    scale, grows the covariance by the odometry's error model (scale error,
//    noise per step, per metre and per degree);
//  - Innovation: how far an image estimate is from the prediction, in
//    standard deviations (the odometry consistency check);
//  - Fuse: an accepted estimate becomes the pose, the covariance shrinks, and
//    the odometry's scale is re-estimated from the motion the images saw.
// Planar motion uses the three floor dimensions (two translations, the turn
// about up); free motion all six.
#include <optional>
#include <utility>

#include "core/geometry/rigid3.h"
#include "core/io/sequence.h"

namespace ulysse {

// The odometry's error model. Defaults: a wheel odometry that may report
// anything from half to one and a half times the true motion (calibrated
// online), with a few millimetres and a tenth of a degree of noise per step.
struct OdometryErrorModel {
  double scale_min = 0.5;          // odometry motion / true motion, lowest plausible...
  double scale_max = 1.5;          // ...and highest (translation and heading alike)
  double noise_m = 0.005;          // per step, each floor axis
  double noise_per_m = 0.05;       // per metre travelled
  double noise_deg = 0.15;         // heading, per step
  double noise_deg_per_deg = 0.05; // per degree turned
  double noise_deg_per_m = 0.5;    // per metre travelled
  // The calibration's memory: older steps weigh exp(-1) after this many.
  double calibration_memory_steps = 40;
  // How precisely an image measures one step's motion (for the calibration).
  double visual_step_noise_m = 0.015;
  double visual_step_noise_deg = 0.3;
  // Until a step has taught the scale, the range's middle may put the
  // prediction up to twice the true step ahead (or half of it behind), farther
  // than M4 converges: the tracker then tries the odometry's motion at this
  // many scales over the range (translation and heading each) and predicts
  // with the one whose pose explains the image best. 1: the middle only.
  int scale_search_steps = 5;
};

// Prediction by constant velocity (no odometry): the uncertainty of one step
// is a floor plus a fraction of the last step's motion.
struct ConstantVelocityModel {
  double position_fraction_of_depth = 0.05;  // floor: this fraction of the scene's depth (m)
  double rotation_deg = 3.0;                 // floor
  double velocity_fraction = 1.0;            // of the last step's translation and rotation
};

struct MotionFilterState {
  bool valid = false;
  Rigid3 world_from_cam;                 // the belief's mean
  Matrix6 covariance = Matrix6::Zero();  // world perturbation, ROS order
  // Odometry scale calibration (true motion / odometry motion), as a running
  // Bayesian regression: information and information-weighted sum.
  double translation_information = 0, translation_sum = 0;
  double rotation_information = 0, rotation_sum = 0;
  int steps_since_fused = 0;             // predictions since the last fused estimate
  double distance_since_fused_m = 0;     // odometry travel since then
};

// One step's odometry or constant-velocity motion, as the filter needs it.
struct PredictedMotion {
  Rigid3 prev_cam_from_cam;        // the motion applied (scaled odometry, or constant velocity)
  Rigid3 raw_prev_cam_from_cam;    // the odometry's own motion (unscaled)
  bool from_odometry = false;
};

class MotionFilter {
 public:
  MotionFilter(MotionModel model, const Vector3& up, OdometryErrorModel odometry,
               ConstantVelocityModel constant_velocity);

  const MotionFilterState& state() const { return state_; }
  void Restore(const MotionFilterState& state) { state_ = state; }

  // A pose known to be right (initial pose, reset, relocalization), with its
  // uncertainty. Keeps the odometry calibration.
  void Reset(const Rigid3& world_from_cam, const Matrix6& covariance);

  // The odometry's robot motion (prev_robot_from_robot) as a camera motion,
  // scaled by the calibration; `robot_from_cam` is the mount.
  PredictedMotion OdometryMotion(const Rigid3& prev_robot_from_robot, const Rigid3& robot_from_cam) const;
  // The same at given scales (true / odometry), not the calibration's.
  PredictedMotion OdometryMotion(const Rigid3& prev_robot_from_robot, const Rigid3& robot_from_cam,
                                 double translation_scale, double rotation_scale) const;
  // Moves the belief by `motion` and grows its covariance; `scene_depth_m`
  // sets the constant-velocity floor.
  void Predict(const PredictedMotion& motion, double scene_depth_m);

  // Mahalanobis distance (in sigmas) of an estimate from the belief, with
  // the estimate's own covariance added; over the filter's dimensions.
  double Innovation(const Rigid3& world_from_cam, const Matrix6& estimate_covariance) const;
  // The threshold on Innovation for a normal quantile z (3.09: 99.9 %), from
  // the chi-square of the filter's dimensions.
  double InnovationGate(double z) const;

  // Accepts an estimate: it becomes the belief, the covariance the fusion of
  // both. `calibrate_from` is the previous fused pose when this step follows
  // it directly (the odometry calibration then learns from the step).
  void Fuse(const Rigid3& world_from_cam, const Matrix6& estimate_covariance,
            const std::optional<PredictedMotion>& step_motion, const Rigid3* calibrate_from);

  // The scales (true / odometry motion; translation, heading) by which the
  // odometry's step carries `from` closest to `to`, within ScaleRange(); the
  // calibration's own where the step hardly moves (turns) that way.
  std::pair<double, double> ScalesOfStep(const Rigid3& from, const Rigid3& to,
                                         const PredictedMotion& odometry_step) const;

  // Calibrated odometry scale (true / odometry) and its standard deviation.
  double TranslationScale() const;
  double TranslationScaleSigma() const;
  double RotationScale() const;
  double RotationScaleSigma() const;
  // Moves the calibrated scale's mean to `scale` (clamped to ScaleRange()),
  // as certain as it was (0 or less: unchanged): a track that starts from a
  // candidate whose own steps showed the scale.
  void SetTranslationScale(double scale);
  void SetRotationScale(double scale);
  // Whether fused steps have taught the scale as much as its prior says
  // (information at least twice the prior's); until then the calibrated
  // scale is the plausible range's middle, or barely moved from it.
  bool TranslationScaleLearnt() const;
  bool RotationScaleLearnt() const;
  // The plausible range of true / odometry motion: 1/scale_max..1/scale_min.
  std::pair<double, double> ScaleRange() const;

  // The belief's covariance restricted to the filter's dimensions, as a full
  // 6x6 (other dimensions zero): what M2's prior uses.
  Matrix6 ActiveCovariance() const;
  // Standard deviations of the belief: position (largest axis, m), rotation (deg).
  double PositionSigma() const;
  double RotationSigmaDeg() const;
  // The belief and an estimate weighed by their information, over the
  // filter's dimensions (the belief keeps the others); neither becomes the
  // belief. *covariance (if given): the mean's.
  Rigid3 WeighedMean(const Rigid3& world_from_cam, const Matrix6& estimate_covariance,
                     Matrix6* covariance = nullptr) const;
  // The same of any covariance, over the filter's dimensions.
  double PositionSigma(const Matrix6& covariance) const;
  double RotationSigmaDeg(const Matrix6& covariance) const;

  int dimensions() const { return model_ == MotionModel::kPlanar ? 3 : 6; }

 private:
  // Columns: the filter's dimensions as world perturbations (6 x dims).
  Eigen::MatrixXd Basis() const;
  // A step from `from` to `to` against the odometry's (unscaled) step: the
  // odometry's floor distance and the seen one along its direction; the
  // odometry's turn and the seen one about its axis (up when planar).
  struct StepComparison {
    double odometry_m = 0, seen_m = 0, odometry_deg = 0, seen_deg = 0;
  };
  StepComparison CompareStep(const Rigid3& from, const Rigid3& to, const PredictedMotion& odometry_step) const;

  MotionModel model_;
  Vector3 up_;
  OdometryErrorModel odometry_;
  ConstantVelocityModel constant_velocity_;
  MotionFilterState state_;
};

}  // namespace ulysse
