#include "core/tracking/m4_matching.h"

#include <gtest/gtest.h>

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

VisibleEdge Edge(int id, Vector2 a, Vector2 b) {
  VisibleEdge e;
  e.edge_id = id;
  e.p1 = a;
  e.p2 = b;
  e.P1 = Vector3(a.x(), a.y(), 1);
  e.P2 = Vector3(b.x(), b.y(), 1);
  return e;
}

// A fake matcher returning `counts[round]` matches, recording the thresholds.
struct FakeMatcher {
  explicit FakeMatcher(std::vector<int> c) : counts(std::move(c)) {}
  std::vector<int> counts;
  std::vector<double> thresholds;
  std::vector<M4Match> operator()(const Rigid3&, double threshold) {
    const int n = counts[std::min(thresholds.size(), counts.size() - 1)];
    thresholds.push_back(threshold);
    std::vector<M4Match> out(n);
    for (int i = 0; i < n; ++i) out[i].edge_id = i;
    return out;
  }
};

TEST(M4Loop, StopsWhenTheMatchCountIsStableAtTheFineThreshold) {
  FakeMatcher matcher({5, 9, 12, 14, 14, 14, 20});
  int solves = 0, final_solves = 0;
  auto solve = [&](const std::vector<M4Match>&, const Rigid3& start, bool final_round) {
    ++solves;
    final_solves += final_round;
    LinePoseSummary s;
    s.cam_from_world = Rigid3(start.rotation, start.translation + Vector3(0, 0, 1));
    return s;
  };
  M4LoopOptions o;  // 8 px, coarse 3x: 24, 12, 8, 8, 8
  const M4LoopResult r = RunM4Loop(Rigid3(), std::ref(matcher), solve, o);
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.counts, (std::vector<int>{5, 9, 12, 14, 14}));
  EXPECT_EQ(r.thresholds, (std::vector<double>{24, 12, 8, 8, 8}));
  EXPECT_EQ(r.rounds, 5);
  EXPECT_EQ(solves, 5);       // M2 after every matching
  EXPECT_EQ(final_solves, 1); // the last one is flagged (covariance)
  EXPECT_EQ(r.matches.size(), 14u);
  EXPECT_NEAR(r.cam_from_world.translation.z(), 5.0, 1e-12);  // each solve moved the pose
}

TEST(M4Loop, EqualCountsDuringCoarseRoundsDoNotStop) {
  FakeMatcher matcher({10, 10, 10, 10});
  auto solve = [](const std::vector<M4Match>&, const Rigid3& start, bool) {
    LinePoseSummary s;
    s.cam_from_world = start;
    return s;
  };
  M4LoopOptions o;
  o.coarse_distance_scale = 4;  // 32, 16, 8, 8
  const M4LoopResult r = RunM4Loop(Rigid3(), std::ref(matcher), solve, o);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.rounds, 4);  // stable only once two fine rounds agree
}

TEST(M4Loop, WithoutCoarseRoundsItIsThePapersRule) {
  FakeMatcher matcher({7, 11, 11});
  auto solve = [](const std::vector<M4Match>&, const Rigid3& start, bool) {
    LinePoseSummary s;
    s.cam_from_world = start;
    return s;
  };
  M4LoopOptions o;
  o.coarse_distance_scale = 1;
  const M4LoopResult r = RunM4Loop(Rigid3(), std::ref(matcher), solve, o);
  EXPECT_EQ(r.rounds, 3);
  EXPECT_EQ(r.counts, (std::vector<int>{7, 11, 11}));
}

TEST(M4Loop, CapsRoundsAndFailsOnTooFewMatches) {
  FakeMatcher growing({4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15});
  auto solve = [](const std::vector<M4Match>&, const Rigid3& start, bool) {
    LinePoseSummary s;
    s.cam_from_world = start;
    return s;
  };
  M4LoopOptions o;
  o.max_rounds = 6;
  const M4LoopResult capped = RunM4Loop(Rigid3(), std::ref(growing), solve, o);
  EXPECT_TRUE(capped.ok);
  EXPECT_EQ(capped.rounds, 6);
  EXPECT_NE(capped.message.find("6 rounds"), std::string::npos);

  FakeMatcher few({2});
  const M4LoopResult failed = RunM4Loop(Rigid3(), std::ref(few), solve, M4LoopOptions{});
  EXPECT_FALSE(failed.ok);
  EXPECT_NE(failed.message.find("2 matched"), std::string::npos) << failed.message;
}

TEST(M4Match, BestSegmentPerEdgeAndOneEdgePerSegment) {
  const std::vector<VisibleEdge> visible = {Edge(0, {100, 100}, {300, 100}),
                                            Edge(1, {100, 106}, {300, 106}),  // near edge 0
                                            Edge(2, {400, 100}, {400, 300})};
  const std::vector<Segment> segments = {
      Seg({110, 101}, {290, 101}),  // best for edge 0 (and close to edge 1 too)
      Seg({120, 104}, {280, 104}),  // between: edge 1's best once segment 0 is taken
      Seg({402, 110}, {402, 290}),  // edge 2
      Seg({400, 120}, {400, 200}),  // edge 2 too: on the line, so the best
      Seg({500, 100}, {510, 100}),  // too short
  };
  M4MatchOptions o;
  const std::vector<M4Match> m = MatchM4(visible, segments, {}, o);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].edge_id, 0);
  EXPECT_EQ(m[0].segment_index, 0);
  EXPECT_EQ(m[1].edge_id, 1);
  EXPECT_EQ(m[1].segment_index, 1);
  EXPECT_EQ(m[2].edge_id, 2);
  EXPECT_EQ(m[2].segment_index, 3);
  EXPECT_EQ(m[2].match.s1, segments[3].p1);
  EXPECT_EQ(m[2].match.P1, visible[2].P1);
}

TEST(M4Match, ThresholdsAndGradient) {
  const std::vector<VisibleEdge> visible = {Edge(3, {100, 100}, {300, 100})};
  M4MatchOptions o;  // 8 px, 10 deg, overlap 0.2
  EXPECT_TRUE(MatchM4(visible, {Seg({100, 109}, {300, 109})}, {}, o).empty());  // 9 px
  EXPECT_EQ(MatchM4(visible, {Seg({100, 107}, {300, 107})}, {}, o).size(), 1u);
  EXPECT_TRUE(MatchM4(visible, {Seg({180, 94}, {220, 102})}, {}, o).empty());  // 11.3 deg, 4 px
  EXPECT_TRUE(MatchM4(visible, {Seg({310, 100}, {400, 100})}, {}, o).empty());  // no overlap
  const std::map<int, Segment> prev = {{3, Seg({0, 0}, {1, 0}, 1.57, 50)}};
  EXPECT_TRUE(MatchM4(visible, {Seg({100, 100}, {300, 100}, -1.57, 50)}, prev, o).empty());
  EXPECT_EQ(MatchM4(visible, {Seg({100, 100}, {300, 100}, 1.6, 55)}, prev, o).size(), 1u);
  o.check_gradient = false;
  EXPECT_EQ(MatchM4(visible, {Seg({100, 100}, {300, 100}, -1.57, 50)}, prev, o).size(), 1u);
}

}  // namespace
}  // namespace ulysse
