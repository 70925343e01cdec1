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

}  // namespace
}  // namespace ulysse
