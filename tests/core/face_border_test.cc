// Lines inside a face are not its border edge (core/tracking/face_border.h).
#include <gtest/gtest.h>

#include <vector>

#include "core/features/detector_util.h"
#include "core/tracking/face_border.h"
#include "core/tracking/m4_matching.h"

namespace ulysse {
namespace {

Segment Seg(const Vector2& a, const Vector2& b) { return MakeSegment(a, b); }

// A horizontal model edge at y = 200 from x = 100 to 300, its face below it
// in the image (y grows downwards: cross(p2 - p1, (0, 1)) > 0, the left side).
// The candidates MarkLinesInsideFace keeps (not inside the face), in order.
std::vector<int> Kept(const VisibleEdge& edge, const std::vector<Segment>& s, const std::vector<int>& candidates,
                      const std::vector<char>& may_be_outer) {
  std::vector<char> inside;
  MarkLinesInsideFace(edge, s, FaceBorderOptions{}, candidates, may_be_outer, &inside);
  EXPECT_EQ(inside.size(), candidates.size());
  std::vector<int> kept;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (!inside[i]) kept.push_back(candidates[i]);
  }
  return kept;
}

VisibleEdge EdgeWithFaceBelow() {
  VisibleEdge v;
  v.edge_id = 7;
  v.p1 = {100, 200};
  v.p2 = {300, 200};
  v.P1 = {0, 0, 5};
  v.P2 = {1, 0, 5};
  v.face_side = 1;
  return v;
}

TEST(FaceBorder, OnlyAParallelLineCloseBeyondMakesALineInsideTheFace) {
  const VisibleEdge edge = EdgeWithFaceBelow();
  const FaceBorderOptions o;
  const Segment stripe = Seg({290, 201}, {110, 201});  // 1 px inside the face, drawn the other way
  EXPECT_TRUE(RunsBeyond(edge, stripe, Seg({105, 197}, {295, 197}), o));   // 4 px above: the border
  EXPECT_FALSE(RunsBeyond(edge, Seg({105, 197}, {295, 197}), stripe, o));  // the border is not inside
  EXPECT_FALSE(RunsBeyond(edge, stripe, Seg({105, 200.5}, {295, 200.5}), o));  // 0.5 px: the same line
  EXPECT_FALSE(RunsBeyond(edge, stripe, Seg({105, 180}, {295, 180}), o));  // 21 px: another line
  EXPECT_FALSE(RunsBeyond(edge, stripe, Seg({105, 197}, {295, 217}), o));  // 6 deg: not parallel
  EXPECT_FALSE(RunsBeyond(edge, stripe, Seg({275, 197}, {335, 197}), o));  // a quarter of the shorter
  // Faces on both sides (a crease seen from the front), or none: no side to judge by.
  VisibleEdge crease = edge;
  crease.face_side = 0;
  EXPECT_FALSE(RunsBeyond(crease, stripe, Seg({105, 197}, {295, 197}), o));
  // With the face above, the line below is the outer one.
  VisibleEdge above = edge;
  above.face_side = -1;
  EXPECT_TRUE(RunsBeyond(above, Seg({105, 197}, {295, 197}), stripe, o));
  FaceBorderOptions off;
  off.enabled = false;
  EXPECT_FALSE(RunsBeyond(edge, stripe, Seg({105, 197}, {295, 197}), off));
}

TEST(FaceBorder, MarksTheCandidatesInsideTheFace) {
  const VisibleEdge edge = EdgeWithFaceBelow();
  const std::vector<Segment> s = {Seg({110, 203}, {290, 203}),   // 0: inside, 3 px below the border
                                  Seg({105, 194}, {295, 194}),   // 1: 6 px above: outside, a background line
                                  Seg({100, 200}, {300, 200}),   // 2: the border
                                  Seg({120, 206}, {280, 206})};  // 3: inside
  // 2 has 1 beyond it as well: of lines that all pass, only the outermost stays.
  EXPECT_EQ(Kept(edge, s, {3, 2, 1, 0}, std::vector<char>(4, 1)), std::vector<int>({1}));
  // When another model edge explains line 1 better, it is not the border's
  // outer line: the border (2) stays, the lines inside it go.
  EXPECT_EQ(Kept(edge, s, {3, 2, 1, 0}, {1, 1, 0, 1}), std::vector<int>({2, 1}));
  EXPECT_EQ(Kept(edge, s, {0}, {1}), std::vector<int>({0}));  // nothing beyond it among the candidates
}

TEST(FaceBorder, M4MatchesTheBorderNotTheCloserStripe) {
  const VisibleEdge edge = EdgeWithFaceBelow();
  const std::vector<Segment> s = {Seg({105, 197}, {295, 197}), Seg({110, 201}, {290, 201})};
  M4MatchOptions o;
  std::vector<M4Match> judged = MatchM4({edge}, s, {}, o);
  ASSERT_EQ(judged.size(), 1u);
  EXPECT_EQ(judged[0].segment_index, 0);
  // Without the test the stripe is closer and wins.
  o.face_border.enabled = false;
  std::vector<M4Match> plain = MatchM4({edge}, s, {}, o);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].segment_index, 1);
}

}  // namespace
}  // namespace ulysse
