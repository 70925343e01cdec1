#include "core/tracking/motion_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace ulysse {
namespace {

Vector3 RotationVectorOf(const Eigen::Quaterniond& q) { return RotationVector(q.toRotationMatrix()); }

// Shorter steps (turns) tell the scale nothing above the image's noise.
constexpr double kMinCalibrationStepM = 1e-3;
constexpr double kMinCalibrationTurnDeg = 0.2;

// Prior of the calibration: the middle of the plausible range of true /
// odometry motion, the range being +-2 sigma.
struct ScalePrior {
  double mean, information;
};
// True / odometry motion: 1/scale_max..1/scale_min.
std::pair<double, double> ScaleRangeOf(const OdometryErrorModel& m) {
  return {1.0 / std::max(m.scale_max, 1e-6), 1.0 / std::max(m.scale_min, 1e-6)};
}

ScalePrior MakeScalePrior(const OdometryErrorModel& m) {
  const auto [lo, hi] = ScaleRangeOf(m);
  const double sigma = std::max(1e-3, (hi - lo) / 4.0);
  return {0.5 * (lo + hi), 1.0 / (sigma * sigma)};
}

// Running regression y = k x with forgetting towards the prior.
void UpdateScale(const ScalePrior& prior, double forget, double x, double y, double noise, double* information,
                 double* sum) {
  const double w = 1.0 / (noise * noise);
  *information = prior.information + forget * (*information - prior.information) + w * x * x;
  *sum = prior.mean * prior.information + forget * (*sum - prior.mean * prior.information) + w * x * y;
}

}  // namespace

MotionFilter::MotionFilter(MotionModel model, const Vector3& up, OdometryErrorModel odometry,
                           ConstantVelocityModel constant_velocity)
    : model_(model), up_(up.norm() > 1e-12 ? up.normalized() : Vector3::UnitY()), odometry_(odometry),
      constant_velocity_(constant_velocity) {
  const ScalePrior prior = MakeScalePrior(odometry_);
  state_.translation_information = state_.rotation_information = prior.information;
  state_.translation_sum = state_.rotation_sum = prior.mean * prior.information;
}

Eigen::MatrixXd MotionFilter::Basis() const {
  if (model_ == MotionModel::kFree) return Matrix6::Identity();
  Eigen::Index axis = 0;
  up_.cwiseAbs().minCoeff(&axis);
  const Vector3 e1 = (Vector3::Unit(axis) - up_ * up_(axis)).normalized();
  const Vector3 e2 = up_.cross(e1);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  B.block<3, 1>(0, 0) = e1;
  B.block<3, 1>(0, 1) = e2;
  B.block<3, 1>(3, 2) = up_;
  return B;
}

void MotionFilter::Reset(const Rigid3& world_from_cam, const Matrix6& covariance) {
  state_.valid = world_from_cam.IsFinite() && covariance.allFinite();
  state_.world_from_cam = world_from_cam;
  state_.covariance = covariance;
  state_.steps_since_fused = 0;
  state_.distance_since_fused_m = 0;
}

std::pair<double, double> MotionFilter::ScaleRange() const { return ScaleRangeOf(odometry_); }
bool MotionFilter::TranslationScaleLearnt() const {
  return state_.translation_information >= 2 * MakeScalePrior(odometry_).information;
}
bool MotionFilter::RotationScaleLearnt() const {
  return state_.rotation_information >= 2 * MakeScalePrior(odometry_).information;
}

double MotionFilter::TranslationScale() const {
  const auto [lo, hi] = ScaleRange();
  return std::clamp(state_.translation_sum / state_.translation_information, lo, hi);
}
double MotionFilter::TranslationScaleSigma() const { return 1.0 / std::sqrt(state_.translation_information); }
double MotionFilter::RotationScale() const {
  const auto [lo, hi] = ScaleRange();
  return std::clamp(state_.rotation_sum / state_.rotation_information, lo, hi);
}
void MotionFilter::SetTranslationScale(double scale) {
  if (!(scale > 0)) return;
  const auto [lo, hi] = ScaleRange();
  state_.translation_sum = std::clamp(scale, lo, hi) * state_.translation_information;
}
void MotionFilter::SetRotationScale(double scale) {
  if (!(scale > 0)) return;
  const auto [lo, hi] = ScaleRange();
  state_.rotation_sum = std::clamp(scale, lo, hi) * state_.rotation_information;
}
double MotionFilter::RotationScaleSigma() const { return 1.0 / std::sqrt(state_.rotation_information); }

PredictedMotion MotionFilter::OdometryMotion(const Rigid3& prev_robot_from_robot,
                                             const Rigid3& robot_from_cam) const {
  return OdometryMotion(prev_robot_from_robot, robot_from_cam, TranslationScale(), RotationScale());
}

PredictedMotion MotionFilter::OdometryMotion(const Rigid3& prev_robot_from_robot, const Rigid3& robot_from_cam,
                                             double translation_scale, double rotation_scale) const {
  const Vector3 rv = RotationVectorOf(prev_robot_from_robot.rotation);
  const Rigid3 scaled(AxisAngle(rv.norm() > 1e-15 ? Vector3(rv.normalized()) : up_, rv.norm() * rotation_scale),
                      prev_robot_from_robot.translation * translation_scale);
  PredictedMotion m;
  m.prev_cam_from_cam = robot_from_cam.Inverse() * scaled * robot_from_cam;
  m.raw_prev_cam_from_cam = robot_from_cam.Inverse() * prev_robot_from_robot * robot_from_cam;
  m.from_odometry = true;
  return m;
}

void MotionFilter::Predict(const PredictedMotion& motion, double scene_depth_m) {
  if (!state_.valid) return;
  const Rigid3 previous = state_.world_from_cam;
  const Rigid3 next = previous * motion.prev_cam_from_cam;
  if (!next.IsFinite()) return;
  const bool planar = model_ == MotionModel::kPlanar;
  const Matrix3 floor = planar ? Matrix3(Matrix3::Identity() - up_ * up_.transpose()) : Matrix3::Identity();
  const Matrix3 R_prev = previous.RotationMatrix();

  // A rotation error before the step turns its displacement.
  const Vector3 d = next.translation - previous.translation;
  Matrix6 F = Matrix6::Identity();
  F.block<3, 3>(0, 3) = -Skew(d);
  Matrix6 Q = Matrix6::Zero();
  double distance = 0;
  if (motion.from_odometry) {
    const Vector3 raw_d = floor * (R_prev * motion.raw_prev_cam_from_cam.translation);
    distance = raw_d.norm();
    const Vector3 raw_rv = R_prev * RotationVectorOf(motion.raw_prev_cam_from_cam.rotation);
    const double turn_deg = Rad2Deg(planar ? std::abs(raw_rv.dot(up_)) : raw_rv.norm());
    const OdometryErrorModel& o = odometry_;
    const double across2 = o.noise_m * o.noise_m + std::pow(o.noise_per_m * distance, 2);
    const double along2 = across2 + std::pow(TranslationScaleSigma() * distance, 2);
    const double yaw_deg2 = o.noise_deg * o.noise_deg + std::pow(o.noise_deg_per_deg * turn_deg, 2) +
                            std::pow(o.noise_deg_per_m * distance, 2) +
                            std::pow(RotationScaleSigma() * turn_deg, 2);
    const Vector3 u = distance > 1e-9 ? Vector3(raw_d / distance) : Vector3::Zero();
    Q.block<3, 3>(0, 0) = across2 * (floor - u * u.transpose()) + along2 * u * u.transpose();
    const double yaw2 = std::pow(Deg2Rad(1.0), 2) * yaw_deg2;
    Q.block<3, 3>(3, 3) = planar ? Matrix3(yaw2 * up_ * up_.transpose()) : Matrix3(yaw2 * Matrix3::Identity());
  } else {
    const ConstantVelocityModel& c = constant_velocity_;
    distance = (floor * d).norm();
    const double rotation_deg = Rad2Deg(RotationVectorOf(motion.prev_cam_from_cam.rotation).norm());
    const double sigma_t = c.position_fraction_of_depth * std::max(scene_depth_m, 0.0) + c.velocity_fraction * distance;
    const double sigma_r = Deg2Rad(c.rotation_deg + c.velocity_fraction * rotation_deg);
    Q.block<3, 3>(0, 0) = sigma_t * sigma_t * floor;
    Q.block<3, 3>(3, 3) = sigma_r * sigma_r * (planar ? Matrix3(up_ * up_.transpose()) : Matrix3::Identity());
  }
  state_.covariance = F * state_.covariance * F.transpose() + Q;
  state_.world_from_cam = next;
  ++state_.steps_since_fused;
  state_.distance_since_fused_m += distance;
}

double MotionFilter::Innovation(const Rigid3& world_from_cam, const Matrix6& estimate_covariance) const {
  if (!state_.valid || !world_from_cam.IsFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::MatrixXd B = Basis();
  const Eigen::VectorXd x = B.transpose() * WorldPerturbation(state_.world_from_cam, world_from_cam);
  const Eigen::MatrixXd S = B.transpose() * (state_.covariance + estimate_covariance) * B;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  if (ldlt.info() != Eigen::Success || !S.allFinite()) return std::numeric_limits<double>::infinity();
  const double nis = x.dot(ldlt.solve(x));
  return nis >= 0 ? std::sqrt(nis) : std::numeric_limits<double>::infinity();
}

double MotionFilter::InnovationGate(double z) const {
  // Wilson-Hilferty: the chi-square quantile of k dimensions at the normal
  // quantile z (3.09: 99.9 %), as a Mahalanobis distance.
  const double k = dimensions();
  const double a = 2.0 / (9.0 * k);
  return std::sqrt(k * std::pow(1.0 - a + z * std::sqrt(a), 3));
}

MotionFilter::StepComparison MotionFilter::CompareStep(const Rigid3& from, const Rigid3& to,
                                                       const PredictedMotion& odometry_step) const {
  const bool planar = model_ == MotionModel::kPlanar;
  const Matrix3 floor = planar ? Matrix3(Matrix3::Identity() - up_ * up_.transpose()) : Matrix3::Identity();
  const Matrix3 R_from = from.RotationMatrix();
  StepComparison c;
  // Along the odometry's direction: the scale; across, nothing to learn.
  const Vector3 seen = floor * (to.translation - from.translation);
  const Vector3 odo = floor * (R_from * odometry_step.raw_prev_cam_from_cam.translation);
  c.odometry_m = odo.norm();
  c.seen_m = c.odometry_m > 1e-12 ? seen.dot(odo / c.odometry_m) : 0.0;
  const Vector3 odo_rv = R_from * RotationVectorOf(odometry_step.raw_prev_cam_from_cam.rotation);
  const Vector3 seen_rv = RotationVector(to.RotationMatrix() * R_from.transpose());
  const Vector3 axis = planar ? up_ : (odo_rv.norm() > 1e-12 ? Vector3(odo_rv.normalized()) : up_);
  c.odometry_deg = Rad2Deg(odo_rv.dot(axis));
  c.seen_deg = Rad2Deg(seen_rv.dot(axis));
  return c;
}

std::pair<double, double> MotionFilter::ScalesOfStep(const Rigid3& from, const Rigid3& to,
                                                     const PredictedMotion& odometry_step) const {
  const StepComparison c = CompareStep(from, to, odometry_step);
  const auto [lo, hi] = ScaleRange();
  const double t = c.odometry_m > kMinCalibrationStepM ? std::clamp(c.seen_m / c.odometry_m, lo, hi)
                                                       : TranslationScale();
  const double r = std::abs(c.odometry_deg) > kMinCalibrationTurnDeg
                       ? std::clamp(c.seen_deg / c.odometry_deg, lo, hi)
                       : RotationScale();
  return {t, r};
}

void MotionFilter::Fuse(const Rigid3& world_from_cam, const Matrix6& estimate_covariance,
                        const std::optional<PredictedMotion>& step_motion, const Rigid3* calibrate_from) {
  const bool planar = model_ == MotionModel::kPlanar;
  if (calibrate_from != nullptr && step_motion && step_motion->from_odometry) {
    const StepComparison c = CompareStep(*calibrate_from, world_from_cam, *step_motion);
    const ScalePrior prior = MakeScalePrior(odometry_);
    const double forget = std::exp(-1.0 / std::max(1.0, odometry_.calibration_memory_steps));
    if (c.odometry_m > kMinCalibrationStepM) {
      UpdateScale(prior, forget, c.odometry_m, c.seen_m, odometry_.visual_step_noise_m,
                  &state_.translation_information, &state_.translation_sum);
    }
    if (std::abs(c.odometry_deg) > kMinCalibrationTurnDeg) {
      UpdateScale(prior, forget, c.odometry_deg, c.seen_deg, odometry_.visual_step_noise_deg,
                  &state_.rotation_information, &state_.rotation_sum);
    }
  }
  const Eigen::MatrixXd B = Basis();
  const Eigen::MatrixXd P = B.transpose() * state_.covariance * B;
  const Eigen::MatrixXd E = B.transpose() * estimate_covariance * B;
  Eigen::MatrixXd post = E;
  if (state_.valid) {
    const Eigen::LDLT<Eigen::MatrixXd> p(P), e(E);
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(P.rows(), P.cols());
    if (p.info() == Eigen::Success && e.info() == Eigen::Success && p.isPositive() && e.isPositive()) {
      post = (p.solve(I) + e.solve(I)).inverse();
    }
  }
  // Never more certain than the image can be (a few mm, a twentieth of a degree).
  for (int i = 0; i < post.rows(); ++i) {
    const bool rotation = planar ? i == 2 : i >= 3;
    post(i, i) += rotation ? std::pow(Deg2Rad(0.05), 2) : 0.002 * 0.002;
  }
  state_.covariance = B * post * B.transpose();
  state_.world_from_cam = world_from_cam;
  state_.valid = true;
  state_.steps_since_fused = 0;
  state_.distance_since_fused_m = 0;
}

Rigid3 MotionFilter::WeighedMean(const Rigid3& world_from_cam, const Matrix6& estimate_covariance,
                                 Matrix6* covariance) const {
  const Eigen::MatrixXd B = Basis();
  const Eigen::MatrixXd P = B.transpose() * state_.covariance * B;
  const Eigen::MatrixXd E = B.transpose() * estimate_covariance * B;
  const Eigen::LDLT<Eigen::MatrixXd> sum(P + E);
  if (!state_.valid || sum.info() != Eigen::Success || !sum.isPositive()) {
    if (covariance) *covariance = estimate_covariance;
    return world_from_cam;
  }
  // Gain P (P + E)^-1 on the offset from the belief to the estimate.
  const Eigen::VectorXd offset = B.transpose() * WorldPerturbation(state_.world_from_cam, world_from_cam);
  const Eigen::MatrixXd gain = sum.solve(P).transpose();
  const Vector6 step = B * (gain * offset);
  if (covariance) *covariance = B * (P - gain * P) * B.transpose();
  const Vector3 rotation = step.tail<3>();
  const Matrix3 R = rotation.norm() > 1e-12 ? AxisAngle(rotation.normalized(), rotation.norm()) : Matrix3::Identity();
  return Rigid3(R * state_.world_from_cam.RotationMatrix(), state_.world_from_cam.translation + step.head<3>());
}

Matrix6 MotionFilter::ActiveCovariance() const {
  const Eigen::MatrixXd B = Basis();
  return B * (B.transpose() * state_.covariance * B) * B.transpose();
}

double MotionFilter::PositionSigma() const { return PositionSigma(state_.covariance); }
double MotionFilter::RotationSigmaDeg() const { return RotationSigmaDeg(state_.covariance); }

double MotionFilter::PositionSigma(const Matrix6& covariance) const {
  Matrix3 block = covariance.block<3, 3>(0, 0);
  if (model_ == MotionModel::kPlanar) {
    const Matrix3 floor = Matrix3::Identity() - up_ * up_.transpose();
    block = floor * block * floor;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(block);
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

double MotionFilter::RotationSigmaDeg(const Matrix6& covariance) const {
  const Matrix3 block = covariance.block<3, 3>(3, 3);
  if (model_ == MotionModel::kPlanar) return Rad2Deg(std::sqrt(std::max(0.0, up_.dot(block * up_))));
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(block);
  return Rad2Deg(std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff())));
}

}  // namespace ulysse
