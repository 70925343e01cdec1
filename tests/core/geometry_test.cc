#include <gtest/gtest.h>

#include <random>

#include "core/geometry/attitude.h"
#include "core/geometry/camera.h"
#include "core/geometry/rigid3.h"

namespace ulysse {
namespace {

Rigid3 RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return Rigid3(Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized(),
                Vector3(u(rng), u(rng), u(rng)));
}

TEST(Rigid3, InverseAndCompose) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Rigid3 a = RandomPose(rng), b = RandomPose(rng);
    const Vector3 x(0.3, -0.2, 1.5);
    EXPECT_LT(((a * b) * x - a * (b * x)).norm(), 1e-12);
    EXPECT_LT((a.Inverse() * (a * x) - x).norm(), 1e-12);
    EXPECT_LT(RotationDistanceDeg(a * a.Inverse(), Rigid3()), 1e-6);
  }
}

TEST(Attitude, RoundTripAndConvention) {
  std::mt19937 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Rigid3 p = RandomPose(rng);
    const Rigid3 q = CamFromWorldFromAttitude(AttitudeFromCamFromWorld(p));
    EXPECT_LT(RotationDistanceDeg(p, q), 1e-7);
    EXPECT_LT((p.translation - q.translation).norm(), 1e-12);
  }
  // R = Rx * Ry * Rz: a pure rotation about y shows up as ry only.
  Attitude a;
  a.ry_deg = 30;
  const Attitude back = AttitudeFromCamFromWorld(CamFromWorldFromAttitude(a));
  EXPECT_NEAR(back.ry_deg, 30, 1e-9);
  EXPECT_NEAR(back.rx_deg, 0, 1e-9);
  EXPECT_NEAR(back.rz_deg, 0, 1e-9);
}

TEST(Camera, DistortUndistortRoundTrip) {
  Camera cam;
  cam.width = 640;
  cam.height = 480;
  cam.fx = cam.fy = 500;
  cam.cx = 320;
  cam.cy = 240;
  cam.distortion = {-0.25, 0.08, 0.001, -0.0005, -0.01};
  ASSERT_FALSE(cam.Validate().has_value());
  for (double u = 0; u <= 640; u += 40) {
    for (double v = 0; v <= 480; v += 40) {
      const Vector2 ideal(u, v);
      EXPECT_LT((cam.Undistort(cam.Distort(ideal)) - ideal).norm(), 1e-6) << u << "," << v;
    }
  }
}

TEST(Camera, ValidateSaysWhatIsWrong) {
  Camera cam;
  EXPECT_NE(cam.Validate()->find("image size"), std::string::npos);
  cam.width = 10;
  cam.height = 10;
  cam.fx = -1;
  EXPECT_NE(cam.Validate()->find("fx"), std::string::npos);
}

}  // namespace
}  // namespace ulysse
