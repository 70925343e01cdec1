#include "core/tracking/m3_matching.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ulysse {
namespace {

Segment Seg(Vector2 a, Vector2 b, double grad_angle = 0, double grad_mag = 0) {
  Segment s;
  s.p1 = a;
  s.p2 = b;
  UpdateGeometry(&s);
  s.gradient_angle = grad_angle;
  s.gradient_magnitude = grad_mag;
  return s;
}

const Vector2 kP1(100, 200), kP2(300, 200);  // a horizontal projected edge, L = 200

TEST(M3Geometry, DistanceAngleCoverage) {
  EXPECT_NEAR(PointLineDistance({150, 210}, kP1, kP2), 10, 1e-12);
  EXPECT_NEAR(LineAngleDeg(kP1, kP2, {0, 0}, {10, 10}), 45, 1e-9);
  EXPECT_NEAR(LineAngleDeg(kP1, kP2, {10, 10}, {0, 0}), 45, 1e-9);  // direction does not count
  EXPECT_NEAR(CoveredLength(kP1, kP2, {50, 210}, {150, 190}), 50, 1e-9);
  EXPECT_NEAR(CoveredLength(kP1, kP2, {250, 0}, {400, 0}), 50, 1e-9);
  EXPECT_NEAR(CoveredLength(kP1, kP2, {400, 0}, {500, 0}), 0, 1e-12);
}

TEST(M3Conditions, DistanceIsTheSumOfBothEndpoints) {
  M3MatchOptions o;  // thdD = 100
  // 45 + 45 = 90 < 100 passes; 55 + 55 = 110 fails even though each is < 100.
  const M3Test near = TestM3Candidate(kP1, kP2, Seg({120, 245}, {280, 245}), nullptr, o);
  EXPECT_TRUE(near.ok) << near.failed;
  EXPECT_NEAR(near.distance_px, 90, 1e-9);
  const M3Test far = TestM3Candidate(kP1, kP2, Seg({120, 255}, {280, 255}), nullptr, o);
  EXPECT_FALSE(far.ok);
  EXPECT_EQ(far.failed, "distance");
}

TEST(M3Conditions, AngleBelowThreshold) {
  M3MatchOptions o;  // 15 degrees
  const double t14 = std::tan(Deg2Rad(14)), t16 = std::tan(Deg2Rad(16));
  const M3Test ok = TestM3Candidate(kP1, kP2, Seg({150, 200}, {250, 200 + 100 * t14}), nullptr, o);
  EXPECT_TRUE(ok.ok) << ok.failed;
  EXPECT_NEAR(ok.angle_deg, 14, 1e-9);
  const M3Test bad = TestM3Candidate(kP1, kP2, Seg({150, 200}, {250, 200 + 100 * t16}), nullptr, o);
  EXPECT_EQ(bad.failed, "angle");
}

TEST(M3Conditions, BothLengthsAbove30) {
  M3MatchOptions o;
  EXPECT_EQ(TestM3Candidate(kP1, kP2, Seg({150, 200}, {175, 200}), nullptr, o).failed, "length");
  EXPECT_TRUE(TestM3Candidate(kP1, kP2, Seg({150, 200}, {185, 200}), nullptr, o).ok);
  // A projected edge of 25 px gets no candidate whatever the segment.
  EXPECT_EQ(TestM3Candidate({100, 200}, {125, 200}, Seg({100, 200}, {200, 200}), nullptr, o).failed,
            "length");
}

TEST(M3Conditions, GradientOrientationAndMagnitude) {
  M3MatchOptions o;  // 45 degrees, 33 %
  const Segment prev = Seg({0, 0}, {1, 0}, Deg2Rad(90), 100);
  auto test = [&](double angle_deg, double magnitude) {
    return TestM3Candidate(kP1, kP2, Seg({150, 200}, {250, 200}, Deg2Rad(angle_deg), magnitude),
                           &prev, o);
  };
  EXPECT_TRUE(test(130, 100).ok);             // 40 degrees off
  EXPECT_EQ(test(140, 100).failed, "gradient");  // 50 degrees off
  EXPECT_EQ(test(-90, 100).failed, "gradient");  // opposite polarity
  EXPECT_TRUE(test(90, 132).ok);              // +32 %
  EXPECT_EQ(test(90, 135).failed, "gradient");   // +35 %
  EXPECT_EQ(test(90, 65).failed, "gradient");    // -35 %
  // Wrap-around: 350 and 10 degrees are 20 apart.
  const Segment prev350 = Seg({0, 0}, {1, 0}, Deg2Rad(350), 100);
  EXPECT_TRUE(TestM3Candidate(kP1, kP2, Seg({150, 200}, {250, 200}, Deg2Rad(10), 100), &prev350, o).ok);
  // No previous gradient (magnitude 0): the test is skipped.
  const Segment none = Seg({0, 0}, {1, 0});
  EXPECT_TRUE(TestM3Candidate(kP1, kP2, Seg({150, 200}, {250, 200}, 3.0, 5), &none, o).ok);
}

TEST(M3Score, MatchesThePapersFormula) {
  M3MatchOptions o;
  // D = 20, dA = 3, R = 100 of L = 200.
  EXPECT_NEAR(M3Score(20, 3, 100, 200, o), 0.5 * 0.8 + 0.25 * 0.8 + 0.25 * 0.5, 1e-12);
  EXPECT_NEAR(M3Score(0, 0, 200, 200, o), 1.0, 1e-12);  // perfect
  // A segment lying exactly on the edge, half its length.
  const M3Test t = TestM3Candidate(kP1, kP2, Seg({150, 200}, {250, 200}), nullptr, o);
  EXPECT_NEAR(t.score, 0.5 + 0.25 + 0.25 * 0.5, 1e-12);
}

TEST(M3Candidates, OnlyPreviouslyMatchedEdgesAndBestThree) {
  std::vector<VisibleEdge> visible(2);
  visible[0].edge_id = 7;
  visible[0].p1 = kP1;
  visible[0].p2 = kP2;
  visible[0].P1 = Vector3(0, 0, 5);
  visible[0].P2 = Vector3(1, 0, 5);
  visible[1] = visible[0];
  visible[1].edge_id = 8;  // same place, but not matched before
  std::vector<Segment> segments;
  for (int dy : {40, 2, 30, 10, 20}) segments.push_back(Seg({120, 200.0 + dy}, {280, 200.0 + dy}));
  segments.push_back(Seg({120, 100}, {280, 100}));  // D = 200: rejected
  M3MatchOptions o;
  const auto cands = FindM3Candidates(visible, segments, {{7, Segment()}}, o);
  ASSERT_EQ(cands.size(), 1u);
  ASSERT_EQ(cands[0].size(), 3u);
  EXPECT_EQ(cands[0][0].edge_id, 7);
  EXPECT_EQ(cands[0][0].segment_index, 1);  // dy 2
  EXPECT_EQ(cands[0][1].segment_index, 3);  // dy 10
  EXPECT_EQ(cands[0][2].segment_index, 4);  // dy 20
  EXPECT_GT(cands[0][0].score, cands[0][1].score);
  EXPECT_EQ(cands[0][0].match.P1, visible[0].P1);
  EXPECT_EQ(cands[0][0].match.s1, segments[1].p1);
}

}  // namespace
}  // namespace ulysse
