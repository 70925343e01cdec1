#include <gtest/gtest.h>

#include "core/tracking/motion_filter.h"

namespace ulysse {
namespace {

Rigid3 Forward(double metres) { return Rigid3(Eigen::Quaterniond::Identity(), Vector3(0, 0, metres)); }

Matrix6 Diagonal(double metres, double degrees) {
  Matrix6 c = Matrix6::Zero();
  c.diagonal() << metres * metres, metres * metres, metres * metres, std::pow(Deg2Rad(degrees), 2),
      std::pow(Deg2Rad(degrees), 2), std::pow(Deg2Rad(degrees), 2);
  return c;
}

MotionFilter PlanarFilter() {
  return MotionFilter(MotionModel::kPlanar, Vector3::UnitY(), OdometryErrorModel{}, ConstantVelocityModel{});
}

// An odometry at either end of its plausible range (scale_min, scale_max of
// the true motion) is consistent with the truth from the first step, and the
// calibration learns its scale from the fused steps.
TEST(MotionFilter, AnOdometryAtEitherEndOfItsRangeIsConsistentAndCalibrated) {
  const OdometryErrorModel model;
  for (const double odometry_share : {model.scale_min, model.scale_max}) {
    SCOPED_TRACE("odometry / true motion " + std::to_string(odometry_share));
    MotionFilter filter = PlanarFilter();
    const Matrix6 image = Diagonal(0.005, 0.1);
    filter.Reset(Rigid3(), image);
    Rigid3 truth;
    for (int step = 0; step < 30; ++step) {
      const Rigid3 previous = truth;
      truth = truth * Forward(0.2);
      const PredictedMotion motion = filter.OdometryMotion(Forward(0.2 * odometry_share), Rigid3());
      filter.Predict(motion, 1.0);
      ASSERT_LE(filter.Innovation(truth, image), filter.InnovationGate(3.09)) << "step " << step;
      filter.Fuse(truth, image, motion, &previous);
    }
    EXPECT_NEAR(filter.TranslationScale(), 1.0 / odometry_share, 0.02);
  }
}

// The scale counts as learnt once fused steps have taught it as much as its
// prior holds: not after a step too short to tell, after one of 5 cm (a turn
// of 1 degree for the heading) it is, and a reset keeps it.
TEST(MotionFilter, TheScaleIsLearntFromOneStepThatTeachesAsMuchAsItsPrior) {
  MotionFilter filter = PlanarFilter();
  const Matrix6 image = Diagonal(0.005, 0.1);
  filter.Reset(Rigid3(), image);
  const auto [lo, hi] = filter.ScaleRange();
  EXPECT_NEAR(lo, 1.0 / 1.5, 1e-12);
  EXPECT_NEAR(hi, 2.0, 1e-12);
  EXPECT_FALSE(filter.TranslationScaleLearnt());
  EXPECT_FALSE(filter.RotationScaleLearnt());
  auto step = [&](const Rigid3& odometry, const Rigid3& true_motion) {
    const Rigid3 previous = filter.state().world_from_cam;
    const PredictedMotion motion = filter.OdometryMotion(odometry, Rigid3());
    filter.Predict(motion, 1.0);
    filter.Fuse(previous * true_motion, image, motion, &previous);
  };
  step(Forward(0.01), Forward(0.01));
  EXPECT_FALSE(filter.TranslationScaleLearnt()) << "1 cm tells the scale little";
  step(Forward(0.06), Forward(0.04));
  EXPECT_TRUE(filter.TranslationScaleLearnt());
  EXPECT_FALSE(filter.RotationScaleLearnt()) << "no turn yet";
  const Rigid3 turn(AxisAngle(Vector3::UnitY(), Deg2Rad(1.5)), Vector3::Zero());
  step(turn, Rigid3(AxisAngle(Vector3::UnitY(), Deg2Rad(1.0)), Vector3::Zero()));
  EXPECT_TRUE(filter.RotationScaleLearnt());
  filter.Reset(Rigid3(), image);
  EXPECT_TRUE(filter.TranslationScaleLearnt());
  EXPECT_TRUE(filter.RotationScaleLearnt());
}

// The odometry's motion at given scales: its translation and its turn each
// multiplied, whatever the calibration holds.
TEST(MotionFilter, TheOdometryMotionAtGivenScalesScalesTranslationAndTurn) {
  const MotionFilter filter = PlanarFilter();
  const Rigid3 odometry(AxisAngle(Vector3::UnitY(), Deg2Rad(10)), Vector3(0.1, 0, 0.3));
  const PredictedMotion m = filter.OdometryMotion(odometry, Rigid3(), 0.5, 2.0);
  EXPECT_TRUE(m.from_odometry);
  EXPECT_TRUE(m.prev_cam_from_cam.translation.isApprox(Vector3(0.05, 0, 0.15), 1e-12));
  EXPECT_NEAR(Rad2Deg(RotationVector(m.prev_cam_from_cam.RotationMatrix()).y()), 20.0, 1e-9);
  EXPECT_TRUE(m.raw_prev_cam_from_cam.translation.isApprox(odometry.translation, 1e-12));
}

// The belief and an estimate weighed by their information: alike, the mean
// is half way and its variance half; a belief a hundred times as certain
// keeps the mean within a hundredth of the way; the filter's dimensions
// only (the belief's height stays); neither becomes the belief.
TEST(MotionFilter, TheWeighedMeanOfBeliefAndEstimateLiesBetweenThemByTheirInformation) {
  MotionFilter filter = PlanarFilter();
  const Rigid3 belief(AxisAngle(Vector3::UnitY(), Deg2Rad(30)), Vector3(1, 1.2, 2));
  filter.Reset(belief, Diagonal(0.02, 0.4));
  const Rigid3 estimate(AxisAngle(Vector3::UnitY(), Deg2Rad(32)), Vector3(1.1, 1.25, 1.96));

  Matrix6 cov;
  const Rigid3 half = filter.WeighedMean(estimate, Diagonal(0.02, 0.4), &cov);
  EXPECT_TRUE(half.translation.isApprox(Vector3(1.05, 1.2, 1.98), 1e-9)) << half.translation.transpose();
  EXPECT_NEAR(RotationDistanceDeg(half, belief), 1.0, 1e-6);
  EXPECT_NEAR(RotationDistanceDeg(half, estimate), 1.0, 1e-6);
  EXPECT_NEAR(filter.PositionSigma(cov), filter.PositionSigma(Diagonal(0.02, 0.4)) / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(filter.RotationSigmaDeg(cov), 0.4 / std::sqrt(2.0), 1e-9);
  EXPECT_TRUE(filter.state().world_from_cam.translation.isApprox(belief.translation, 1e-12));

  // Variances 100 times smaller: the gain is 1/101.
  const Rigid3 near_belief = filter.WeighedMean(estimate, Diagonal(0.2, 4.0), &cov);
  EXPECT_NEAR(PositionDistance(near_belief, belief), std::hypot(0.1, 0.04) / 101, 1e-9);
  EXPECT_NEAR(RotationDistanceDeg(near_belief, belief), 2.0 / 101, 1e-6);
  EXPECT_LT(filter.PositionSigma(cov), filter.PositionSigma(filter.state().covariance));
}

}  // namespace
}  // namespace ulysse
