// Lines inside a face are not its border edge (core/tracking/face_border.h).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "core/features/detector_util.h"
#include "core/tracking/face_border.h"
#include "core/tracking/m4_matching.h"

namespace ulysse {
namespace {

Segment Seg(const Vector2& a, const Vector2& b) { return MakeSegment(a, b); }

// A segment whose image gradient points along `gradient_angle` (radians).
Segment Seg(const Vector2& a, const Vector2& b, double gradient_angle) {
  Segment s = MakeSegment(a, b);
  s.gradient_angle = gradient_angle;
  s.gradient_magnitude = 20;
  return s;
}
constexpr double kUp = -M_PI / 2, kDown = M_PI / 2;  // the brighter side is above / below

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

// The band rule is on by default (face_border.h); these tests say so.
FaceBorderOptions WithBands() {
  FaceBorderOptions o;
  o.refuse_bands = true;
  return o;
}

M4MatchOptions M4WithBands() {
  M4MatchOptions o;
  o.face_border = WithBands();
  return o;
}

TEST(FaceBorder, TheTwoSidesOfAThinBandPairAndABorderBesideItStaysFree) {
  const FaceBorderOptions o = WithBands();
  EXPECT_TRUE(FaceBorderOptions{}.refuse_bands);  // on by default
  // A border at y = 200 (the face below it is brighter), a dark stripe inside
  // the face 3 to 5 px below it, and, far off, a lone line.
  const std::vector<Segment> s = {Seg({100, 200}, {300, 200}, kDown),    // 0: border
                                  Seg({110, 203}, {290, 203}, kUp),      // 1: stripe's near side
                                  Seg({290, 205}, {110, 205}, kDown),    // 2: its far side, drawn the other way
                                  Seg({100, 260}, {300, 260}, kUp),      // 3: 55 px away: alone
                                  Seg({100, 100}, {300, 100}, kUp),      // 4: with 5, the same polarity
                                  Seg({100, 104}, {300, 104}, kUp),      // 5
                                  Seg({100, 140}, {300, 149}, kUp),      // 6: with 7, 2.6 deg apart
                                  Seg({100, 150}, {300, 150}, kDown)};   // 7
  const std::vector<int> partner = FindBandPartners(s, o);
  ASSERT_EQ(partner.size(), s.size());
  // 0's nearest opposite line is 1, but 1's is 2: the stripe pairs, the border is free.
  EXPECT_EQ(partner, std::vector<int>({-1, 2, 1, -1, -1, -1, 7, 6}));
  // Past the angle limit, the same two lines are no band.
  FaceBorderOptions strict = o;
  strict.max_angle_deg = 2;
  EXPECT_EQ(FindBandPartners(s, strict)[6], -1);
  // A border and a print line of another contrast inside it (a real box's
  // printed margin) are no band: a stripe parts the same surfaces twice.
  std::vector<Segment> print = {Seg({100, 200}, {300, 200}, kDown), Seg({100, 204}, {300, 204}, kUp)};
  print[0].gradient_magnitude = 50;
  EXPECT_EQ(FindBandPartners(print, o), std::vector<int>({-1, -1}));
  print[0].gradient_magnitude = 29;  // within 1.5 of 20
  EXPECT_EQ(FindBandPartners(print, o), std::vector<int>({1, 0}));
  // Unknown gradients (no magnitude) never pair; nor does anything when switched off.
  std::vector<Segment> plain = {Seg({100, 200}, {300, 200}), Seg({100, 204}, {300, 204})};
  EXPECT_EQ(FindBandPartners(plain, o), std::vector<int>({-1, -1}));
  FaceBorderOptions off = o;
  off.refuse_bands = false;
  EXPECT_TRUE(FindBandPartners(s, off).empty());
  // Directions on both sides of 0 / 180 deg are parallel too.
  const std::vector<Segment> wrap = {Seg({100, 200}, {300, 199}, kDown), Seg({100, 204}, {300, 205}, kUp)};
  EXPECT_EQ(FindBandPartners(wrap, o), std::vector<int>({1, 0}));
}

TEST(FaceBorder, M4LeavesAnEdgeUnmatchedWhenOnlyAStripeIsSeenNearIt) {
  // The border itself is not seen (its face and the background alike); the
  // stripe's near side is the only line beside it, and its far side deeper in the face.
  const VisibleEdge edge = EdgeWithFaceBelow();
  const std::vector<Segment> s = {Seg({110, 203}, {290, 203}, kUp), Seg({110, 205}, {290, 205}, kDown)};
  M4MatchOptions o = M4WithBands();
  EXPECT_TRUE(MatchM4({edge}, s, {}, o, FindBandPartners(s, o.face_border)).empty());
  // Without the band rule, the near side passes for the border (nothing runs beyond it).
  o.face_border.refuse_bands = false;
  const std::vector<M4Match> plain = MatchM4({edge}, s, {}, o, FindBandPartners(s, o.face_border));
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].segment_index, 0);
  // With the border seen, it is matched and the stripe refused.
  o.face_border.refuse_bands = true;
  const std::vector<Segment> seen = {s[0], s[1], Seg({100, 200}, {300, 200}, kDown)};
  const std::vector<M4Match> border = MatchM4({edge}, seen, {}, o, FindBandPartners(seen, o.face_border));
  ASSERT_EQ(border.size(), 1u);
  EXPECT_EQ(border[0].segment_index, 2);
}

TEST(FaceBorder, OnlyABandOnTheFaceSideIsRefused) {
  // The border and a line 4 px beyond it (away from the face: a background
  // object's side) bound a band outside the face: the border stays the edge's.
  const VisibleEdge edge = EdgeWithFaceBelow();
  const std::vector<Segment> s = {Seg({100, 200}, {300, 200}, kDown), Seg({100, 196}, {300, 196}, kUp)};
  EXPECT_FALSE(OnFaceSide(edge, s[0], s[1]));
  EXPECT_TRUE(OnFaceSide(edge, s[1], s[0]));
  M4MatchOptions o = M4WithBands();
  o.max_distance_px = 3;  // the background line is no candidate itself
  const std::vector<M4Match> m = MatchM4({edge}, s, {}, o, FindBandPartners(s, o.face_border));
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].segment_index, 0);
  // A crease has faces on both sides; a free line none.
  VisibleEdge crease = edge;
  crease.face_side = 0;
  crease.crease = true;
  EXPECT_TRUE(OnFaceSide(crease, s[0], s[1]));
  crease.crease = false;
  EXPECT_FALSE(OnFaceSide(crease, s[0], s[1]));
}

TEST(FaceBorder, AnEdgeMatchedBeforeKeepsItsBorderBesideAStripesLoneSide) {
  // The border and the near side of a stripe whose far side went undetected:
  // a band inside the face. With no history the edge stays unmatched; matched
  // at the previous step (the border's polarity), the gradient test tells the
  // two apart and the border is kept.
  const VisibleEdge edge = EdgeWithFaceBelow();
  const std::vector<Segment> s = {Seg({100, 200}, {300, 200}, kDown), Seg({110, 203}, {290, 203}, kUp)};
  M4MatchOptions o = M4WithBands();
  const std::vector<int> partner = FindBandPartners(s, o.face_border);
  ASSERT_EQ(partner, std::vector<int>({1, 0}));
  EXPECT_TRUE(MatchM4({edge}, s, {}, o, partner).empty());
  const std::map<int, Segment> previous = {{edge.edge_id, s[0]}};
  const std::vector<M4Match> m = MatchM4({edge}, s, previous, o, partner);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].segment_index, 0);
}

TEST(FaceBorder, AStripesSideMatchedOnADoubtfulFrameIsNotHeldToIt) {
  // The border is not seen; a stripe inside its face is, both sides. The
  // edge's match at the previous step was the stripe's near side: the
  // gradient test alone would hold the edge to it (the same polarity) frame
  // after frame. A match no trusted frame stands behind is not spared the
  // band test, and the edge is left unmatched.
  const VisibleEdge edge = EdgeWithFaceBelow();
  const std::vector<Segment> s = {Seg({110, 203}, {290, 203}, kUp), Seg({110, 205}, {290, 205}, kDown)};
  M4MatchOptions o = M4WithBands();
  const std::vector<int> partner = FindBandPartners(s, o.face_border);
  ASSERT_EQ(partner, std::vector<int>({1, 0}));
  const std::map<int, Segment> previous = {{edge.edge_id, s[0]}};
  const std::vector<M4Match> held = MatchM4({edge}, s, previous, o, partner);
  ASSERT_EQ(held.size(), 1u) << "a trusted match's polarity spares the line";
  EXPECT_EQ(held[0].segment_index, 0);
  EXPECT_TRUE(MatchM4({edge}, s, previous, o, partner, {edge.edge_id}).empty());
  // The border seen again, it is matched whatever the history.
  const std::vector<Segment> seen = {s[0], s[1], Seg({100, 200}, {300, 200}, kDown)};
  const std::map<int, Segment> border_before = {{edge.edge_id, seen[2]}};
  const std::vector<M4Match> border =
      MatchM4({edge}, seen, border_before, o, FindBandPartners(seen, o.face_border), {edge.edge_id});
  ASSERT_EQ(border.size(), 1u);
  EXPECT_EQ(border[0].segment_index, 2);
}

TEST(FaceBorder, ABandWhoseOtherSideIsAnotherEdgesIsAThinFace) {
  // A plank's front face seen from the front: its top and bottom edges, 4 px
  // apart, are both model edges; each keeps its own line.
  VisibleEdge top = EdgeWithFaceBelow();
  VisibleEdge bottom = top;
  bottom.edge_id = 8;
  bottom.p1 = {100, 204};
  bottom.p2 = {300, 204};
  bottom.face_side = -1;
  const std::vector<Segment> s = {Seg({100, 200}, {300, 200}, kDown), Seg({100, 204}, {300, 204}, kUp)};
  M4MatchOptions o = M4WithBands();
  const std::vector<int> partner = FindBandPartners(s, o.face_border);
  ASSERT_EQ(partner, std::vector<int>({1, 0}));
  const std::vector<M4Match> m = MatchM4({top, bottom}, s, {}, o, partner);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].edge_id, 7);
  EXPECT_EQ(m[0].segment_index, 0);
  EXPECT_EQ(m[1].edge_id, 8);
  EXPECT_EQ(m[1].segment_index, 1);
}

// A matched line is a choice between two when an unmatched line runs
// parallel, overlapping and close beside it; a line matched too, one far
// away, one crossing or one that runs elsewhere along the same direction is
// no twin.
TEST(FaceBorder, AMatchedLineWithAParallelLineCloseBesideItHasATwin) {
  const std::vector<Segment> s = {
      Seg({100, 200}, {300, 200}),  // 0 matched: a stripe's side 4 px away
      Seg({120, 204}, {280, 204}),  // 1
      Seg({100, 300}, {300, 300}),  // 2 matched: the nearest parallel 20 px away
      Seg({100, 320}, {300, 320}),  // 3
      Seg({400, 100}, {400, 300}),  // 4 matched: the other line beside it is matched too
      Seg({406, 100}, {406, 300}),  // 5 matched
      Seg({500, 100}, {700, 100}),  // 6 matched: crossed, and followed along its line
      Seg({600, 50}, {603, 150}),   // 7
      Seg({720, 103}, {900, 103}),  // 8
      Seg({100, 400}, {300, 400}),  // 9 matched: a line 3 px away at 8 deg
      Seg({100, 403}, {300, 431}),  // 10
  };
  const std::vector<int> matched = {0, 2, 4, 5, 6, 9};
  const std::vector<char> twin = HasParallelTwin(s, matched, FaceBorderOptions{});
  ASSERT_EQ(twin.size(), matched.size());
  EXPECT_TRUE(twin[0]);   // segment 0
  EXPECT_FALSE(twin[1]);  // 2
  EXPECT_FALSE(twin[2]);  // 4
  EXPECT_FALSE(twin[3]);  // 5
  EXPECT_FALSE(twin[4]);  // 6
  EXPECT_FALSE(twin[5]);  // 9
  // The limits are the options' (gap 1.5-16 px).
  FaceBorderOptions narrow;
  narrow.max_gap_px = 3;
  EXPECT_FALSE(HasParallelTwin(s, {0}, narrow)[0]);
  EXPECT_TRUE(HasParallelTwin(s, {2}, FaceBorderOptions{.max_gap_px = 25})[0]);
}

}  // namespace
}  // namespace ulysse
