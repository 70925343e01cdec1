// The Localizer on a small hand-built scene rendered here (two boxes seen by
// a level camera): tracking, and the robustness cases of issue 3.
#include "core/tracking/localizer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "core/estimators/synthetic_lines.h"
#include "core/geometry/attitude.h"
#include "tests/support/two_boxes.h"

namespace ulysse {
namespace {

using testing::Pose;
using testing::TwoBoxes;

// Front faces filled back to front, a shade per face orientation.
cv::Mat Render(const SiteModel& m, const Camera& cam, const Rigid3& world_from_cam) {
  cv::Mat img(cam.height, cam.width, CV_8UC1, cv::Scalar(40));
  const Rigid3 cam_from_world = world_from_cam.Inverse();
  const Vector3 centre = world_from_cam.translation;
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(m.faces.size()); ++i) {
    Vector3 mid = Vector3::Zero();
    for (int v : m.faces[i].vertices) mid += m.vertices[v];
    mid /= m.faces[i].vertices.size();
    if (m.faces[i].normal.dot(centre - mid) <= 0) continue;  // back face
    order.push_back({-(cam_from_world * mid).z(), i});
  }
  std::sort(order.begin(), order.end());
  for (const auto& [depth, i] : order) {
    std::vector<cv::Point> poly;
    for (int v : m.faces[i].vertices) {
      const Vector2 p = cam.ProjectIdeal(cam_from_world * m.vertices[v]);
      poly.emplace_back(cvRound(p.x() * 16), cvRound(p.y() * 16));
    }
    const Vector3& n = m.faces[i].normal;
    const int shade = 110 + static_cast<int>(60 * n.x() + 90 * n.y() + 30 * n.z());
    cv::fillConvexPoly(img, poly, cv::Scalar(std::clamp(shade, 70, 250)), cv::LINE_8, 4);  // aliased: anti-aliased fill biases edges ~0.5 px
  }
  return img;
}

class LocalizerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = TwoBoxes();
    camera_ = DefaultSyntheticCamera();
  }
  Localizer Make(TrackerConfig config = {}) {
    MotionSpec motion;
    motion.model = MotionModel::kPlanar;
    motion.up = Vector3::UnitY();
    return Localizer(model_, camera_, config, motion);
  }
  // Robot pose = camera pose here (identity camera-in-robot).
  std::vector<Rigid3> Trajectory(int n) const {
    std::vector<Rigid3> t;
    for (int i = 0; i < n; ++i) t.push_back(Pose(0.05 * i, -0.08 * i, 1.5 * i));
    return t;
  }
  std::shared_ptr<SiteModel> model_;
  Camera camera_;
};

// Within 3 cm / 0.5 deg of the truth, boxes 3-6.5 m away, 640x480 at f = 500.
constexpr double kMaxT = 0.03, kMaxR = 0.5;

double TErr(const Rigid3& a, const Rigid3& b) { return PositionDistance(a, b); }
double RErr(const Rigid3& a, const Rigid3& b) { return RotationDistanceDeg(a, b); }

TEST_F(LocalizerTest, InitThenTracksWithScaledOdometry) {
  Localizer loc = Make();
  ASSERT_FALSE(loc.Check().has_value()) << *loc.Check();
  const auto truth = Trajectory(6);
  loc.Reset(truth[0]);
  Rigid3 odom;  // 75 % of the true motion, accumulated
  for (int i = 0; i < 6; ++i) {
    if (i > 0) {
      const Rigid3 motion = truth[i - 1].Inverse() * truth[i];
      const Vector3 rv = RotationVector(motion.RotationMatrix());
      const Rigid3 scaled(Matrix3(AxisAngle(rv.normalized(), 0.75 * rv.norm())),
                          Vector3(0.75 * motion.translation));
      odom = odom * scaled;
    }
    const StepResult r = loc.Step(Render(*model_, camera_, truth[i]), Odometry::Absolute(odom));
    SCOPED_TRACE("frame " + std::to_string(i) + " path " + r.path + " reason " + r.reason);
    EXPECT_EQ(r.path, i == 0 ? "init" : r.path);
    EXPECT_NE(r.status, TrackStatus::kLost);
    EXPECT_LT(TErr(r.world_from_cam, truth[i]), kMaxT);
    EXPECT_LT(RErr(r.world_from_cam, truth[i]), kMaxR);
    EXPECT_GE(static_cast<int>(r.matched.size()), 8);
    EXPECT_LT(r.mean_error_px, 1.5);
    EXPECT_GT(r.segments, 0);
    EXPECT_GE(r.times.total_ms, r.times.detect_ms);
    for (const MatchedEdge& e : r.matched) {
      ASSERT_GE(e.edge_id, 0);
      EXPECT_EQ(model_->edges[e.edge_id].v1, e.point_i);
      EXPECT_EQ(model_->edges[e.edge_id].v2, e.point_j);
    }
    // The attitude is that of cam_from_world.
    const Attitude a = r.attitude;
    EXPECT_LT(RotationDistanceDeg(CamFromWorldFromAttitude(a), r.world_from_cam.Inverse()), 1e-6);
  }
  EXPECT_EQ(loc.state().consecutive_lost, 0);
}

TEST_F(LocalizerTest, M3PathFindsThePoseFromABadPrediction) {
  TrackerConfig config;
  config.strategy = "m3";
  Localizer loc = Make(config);
  const Rigid3 start = Pose(0, 0, 0);
  loc.Reset(start);
  ASSERT_NE(loc.Step(Render(*model_, camera_, start), Odometry::None()).status, TrackStatus::kLost);
  // The robot moved 0.25 m and turned 6 degrees; the odometry says it did not move.
  const Rigid3 moved = Pose(0.25, -0.1, 6);
  const StepResult r = loc.Step(Render(*model_, camera_, moved), Odometry::Relative(Rigid3()));
  SCOPED_TRACE(r.reason);
  EXPECT_EQ(r.path.substr(0, 2), "m3");
  EXPECT_GT(r.m3_candidates, 0);
  EXPECT_GT(r.m3_triplets, 0);
  EXPECT_GT(r.accumulator_peak, 0);
  EXPECT_NE(r.status, TrackStatus::kLost);
  EXPECT_LT(TErr(r.world_from_cam, moved), kMaxT);
  EXPECT_LT(RErr(r.world_from_cam, moved), kMaxR);
}

// These scenes (boxes 3-6.5 m away, few edges) fix the position to about
// 1.3 cm alone, at the edge of the default OK bound; the tests below are
// about bad input, not that bound.
TrackerConfig LooserImageSigma() {
  TrackerConfig config;
  config.integrity.max_image_position_sigma_m = 0.02;
  return config;
}

TEST_F(LocalizerTest, BadImagesGiveAStatusAndTrackingGoesOn) {
  Localizer loc = Make(LooserImageSigma());
  const auto truth = Trajectory(8);
  loc.Reset(truth[0]);
  ASSERT_NE(loc.Step(Render(*model_, camera_, truth[0]), Odometry::Absolute(truth[0])).status, TrackStatus::kLost);
  // The next frames fuse the image with the odometry's prediction: OK within
  // three (OK needs two frames in a row that pass, and a tight image sigma).
  StepResult first;
  size_t k = 1;
  for (; k < 4; ++k) {
    first = loc.Step(Render(*model_, camera_, truth[k]), Odometry::Absolute(truth[k]));
    if (first.status == TrackStatus::kOk) break;
  }
  ASSERT_EQ(first.status, TrackStatus::kOk) << first.reason;

  const StepResult black =
      loc.Step(cv::Mat::zeros(480, 640, CV_8UC1), Odometry::Absolute(truth[k]));
  EXPECT_EQ(black.status, TrackStatus::kLost);
  EXPECT_NE(black.reason.find("segments"), std::string::npos) << black.reason;
  // LOST reports the last trusted pose and its age, never an extrapolation.
  EXPECT_TRUE(black.has_last_trusted);
  EXPECT_LT(TErr(black.world_from_cam, first.world_from_cam), 1e-12);
  EXPECT_LT(TErr(black.last_trusted_world_from_cam, first.world_from_cam), 1e-12);
  EXPECT_EQ(black.last_trusted_age_frames, 1);

  const StepResult flat =
      loc.Step(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), Odometry::Absolute(truth[k + 1]));
  EXPECT_EQ(flat.status, TrackStatus::kLost);

  const StepResult small =
      loc.Step(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128)), Odometry::Absolute(truth[k + 2]));
  EXPECT_EQ(small.status, TrackStatus::kLost);
  EXPECT_NE(small.reason.find("320x240"), std::string::npos) << small.reason;
  EXPECT_NE(small.reason.find("640x480"), std::string::npos) << small.reason;

  const StepResult empty = loc.Step(cv::Mat(), Odometry::Absolute(truth[k + 3]));
  EXPECT_EQ(empty.status, TrackStatus::kLost);
  EXPECT_NE(empty.reason.find("empty"), std::string::npos);
  EXPECT_EQ(loc.state().consecutive_lost, 4);
  EXPECT_EQ(empty.last_trusted_age_frames, 4);
  EXPECT_LT(TErr(empty.world_from_cam, first.world_from_cam), 1e-12) << "still the last trusted pose";

  // Back to a real image (in colour this time): recovered.
  cv::Mat colour;
  cv::cvtColor(Render(*model_, camera_, truth[k + 4]), colour, cv::COLOR_GRAY2BGR);
  const StepResult back = loc.Step(colour, Odometry::Absolute(truth[k + 4]));
  SCOPED_TRACE(back.reason);
  EXPECT_NE(back.status, TrackStatus::kLost);
  EXPECT_LT(TErr(back.world_from_cam, truth[k + 4]), kMaxT);
  EXPECT_EQ(loc.state().consecutive_lost, 0);
}

TEST_F(LocalizerTest, NanOdometryIsReportedAndIgnored) {
  Localizer loc = Make(LooserImageSigma());
  const auto truth = Trajectory(6);
  loc.Reset(truth[0]);
  loc.Step(Render(*model_, camera_, truth[0]), Odometry::Absolute(truth[0]));
  Rigid3 nan_pose;
  nan_pose.translation = Vector3(NAN, 0, 0);
  const StepResult r = loc.Step(Render(*model_, camera_, truth[1]), Odometry::Absolute(nan_pose));
  EXPECT_EQ(r.status, TrackStatus::kDegraded);
  EXPECT_NE(r.reason.find("odometry"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.world_from_cam.IsFinite());
  EXPECT_LT(TErr(r.world_from_cam, truth[1]), kMaxT);
  // The next frames with good odometry are tracked again, and OK again
  // (after a frame that was not, OK needs two in a row that pass).
  StepResult n;
  for (int i = 2; i < 6; ++i) {
    n = loc.Step(Render(*model_, camera_, truth[i]), Odometry::Absolute(truth[i]));
    EXPECT_NE(n.status, TrackStatus::kLost) << n.reason;
    EXPECT_LT(TErr(n.world_from_cam, truth[i]), kMaxT);
  }
  EXPECT_EQ(n.status, TrackStatus::kOk) << n.reason;
}

TEST_F(LocalizerTest, ModelEdgeBehindTheCamera) {
  // A free line from in front of the camera to far behind it.
  const int a = static_cast<int>(model_->vertices.size());
  model_->vertices.emplace_back(0.1, 0.0, -3.0);
  model_->vertices.emplace_back(0.1, 0.0, 5.0);
  ModelEdge e;
  e.id = static_cast<int>(model_->edges.size());
  e.v1 = a;
  e.v2 = a + 1;
  model_->edges.push_back(e);
  // And one entirely behind it.
  model_->vertices.emplace_back(-1, 0.5, 2.0);
  model_->vertices.emplace_back(1, 0.5, 2.0);
  e.id++;
  e.v1 = a + 2;
  e.v2 = a + 3;
  model_->edges.push_back(e);
  Localizer loc = Make();
  const auto truth = Trajectory(3);
  loc.Reset(truth[0]);
  for (int i = 0; i < 3; ++i) {
    const StepResult r = loc.Step(Render(*model_, camera_, truth[i]), Odometry::Absolute(truth[i]));
    EXPECT_NE(r.status, TrackStatus::kLost) << r.reason;
    EXPECT_LT(TErr(r.world_from_cam, truth[i]), kMaxT);
    for (const MatchedEdge& m : r.matched) EXPECT_NE(m.edge_id, e.id);
  }
}

TEST_F(LocalizerTest, NotInitialisedOrUnknownDetector) {
  Localizer loc = Make();
  const StepResult r = loc.Step(Render(*model_, camera_, Pose(0, 0, 0)), Odometry::None());
  EXPECT_EQ(r.status, TrackStatus::kLost);
  EXPECT_NE(r.reason.find("initial pose"), std::string::npos) << r.reason;

  TrackerConfig config;
  config.detector.name = "no-such-detector";
  Localizer bad = Make(config);
  ASSERT_TRUE(bad.Check().has_value());
  bad.Reset(Pose(0, 0, 0));
  const StepResult b = bad.Step(Render(*model_, camera_, Pose(0, 0, 0)), Odometry::None());
  EXPECT_EQ(b.status, TrackStatus::kLost);
  EXPECT_FALSE(b.reason.empty());
}

TEST_F(LocalizerTest, RestoredStateContinuesLikeTheOriginal) {
  const auto truth = Trajectory(3);
  Localizer a = Make();
  a.Reset(truth[0]);
  a.Step(Render(*model_, camera_, truth[0]), Odometry::Absolute(truth[0]));
  a.Step(Render(*model_, camera_, truth[1]), Odometry::Absolute(truth[1]));
  Localizer b = Make();
  b.Restore(a.state());
  const StepResult ra = a.Step(Render(*model_, camera_, truth[2]), Odometry::Absolute(truth[2]));
  const StepResult rb = b.Step(Render(*model_, camera_, truth[2]), Odometry::Absolute(truth[2]));
  EXPECT_EQ(ra.status, rb.status);
  EXPECT_LT(TErr(ra.world_from_cam, rb.world_from_cam), 1e-9);
  EXPECT_EQ(ra.matched.size(), rb.matched.size());
}

TEST(TrackStatusText, Names) {
  EXPECT_STREQ(ToString(TrackStatus::kOk), "OK");
  EXPECT_STREQ(ToString(TrackStatus::kDegraded), "DEGRADED");
  EXPECT_STREQ(ToString(TrackStatus::kLost), "LOST");
}

}  // namespace
}  // namespace ulysse
