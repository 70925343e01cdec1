// Solution separation: the pose refitted without its doubtful matches.
#include "core/tracking/solution_separation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/estimators/synthetic_lines.h"

namespace ulysse {
namespace {

// A fit of `matches` from the truth, as M4 would hand it over, with one image
// segment per match.
struct Fit {
  M4Outcome outcome;
  std::vector<Segment> segments;
};

Fit FitOf(const SyntheticLineProblem& p, const std::vector<LineMatch>& matches) {
  Fit f;
  LinePoseOptions o;
  o.compute_covariance = false;
  f.outcome.cam_from_world = EstimateLinePose(matches, p.camera, p.cam_from_world, o).cam_from_world;
  f.outcome.valid = true;
  for (size_t i = 0; i < matches.size(); ++i) {
    M4Match m;
    m.edge_id = static_cast<int>(i);
    m.segment_index = static_cast<int>(i);
    m.match = matches[i];
    f.outcome.matches.push_back(m);
    Segment s;
    s.p1 = matches[i].s1;
    s.p2 = matches[i].s2;
    UpdateGeometry(&s);
    f.segments.push_back(s);
  }
  return f;
}

SyntheticLineProblem Problem() {
  std::mt19937 rng(7);
  SyntheticLineOptions o;
  o.num_lines = 8;
  o.pixel_noise = 0.3;
  o.min_depth = 3;
  o.max_depth = 6;
  return MakeSyntheticLineProblem(rng, o);
}

size_t Longest(const std::vector<LineMatch>& matches) {
  size_t best = 0;
  for (size_t i = 1; i < matches.size(); ++i) {
    if ((matches[i].s2 - matches[i].s1).norm() > (matches[best].s2 - matches[best].s1).norm()) best = i;
  }
  return best;
}

TEST(SolutionSeparation, APoseAllItsLinesAgreeOnStaysPutWithoutAnyOfThem) {
  const SyntheticLineProblem p = Problem();
  const Fit f = FitOf(p, p.matches);
  const IntegrityOptions io;
  const SolutionSeparation s = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  EXPECT_EQ(s.twin_matches, 0);
  EXPECT_TRUE(std::isnan(s.twin_shift_m));  // no twin: not refitted
  ASSERT_TRUE(std::isfinite(s.leave_out_shift_m));
  EXPECT_FALSE(s.LeaveOutExceeds(io)) << s.leave_out_shift_m << " m, " << s.leave_out_shift_deg << " deg";
  EXPECT_FALSE(s.TwinsExceed(io));
}

TEST(SolutionSeparation, APoseThatRestsOnOneLongLineMovesWithoutIt) {
  const SyntheticLineProblem p = Problem();
  // The longest segment is the neighbouring edge's, 25 px aside: the
  // others are right, so the fit leans on it and moves without it.
  std::vector<LineMatch> matches = p.matches;
  LineMatch& wrong = matches[Longest(matches)];
  const Vector2 d = (wrong.s2 - wrong.s1).normalized();
  const Vector2 aside(-d.y() * 25, d.x() * 25);
  wrong.s1 += aside;
  wrong.s2 += aside;
  const Fit f = FitOf(p, matches);
  const IntegrityOptions io;
  const SolutionSeparation s = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  ASSERT_TRUE(std::isfinite(s.leave_out_shift_m));
  EXPECT_TRUE(s.LeaveOutExceeds(io)) << s.leave_out_shift_m << " m, " << s.leave_out_shift_deg << " deg";
  // Disabled: nothing is refitted.
  IntegrityOptions off = io;
  off.enabled = false;
  EXPECT_TRUE(std::isnan(MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, off, {}).leave_out_shift_m));
}

TEST(SolutionSeparation, AMatchWithAParallelLineBesideIsRefittedWithout) {
  const SyntheticLineProblem p = Problem();
  Fit f = FitOf(p, p.matches);
  // An unmatched line 4 px beside the first match's segment: a stripe's
  // other side.
  Segment beside = f.segments[0];
  const Vector2 n(-beside.direction.y(), beside.direction.x());
  beside.p1 += 4 * n;
  beside.p2 += 4 * n;
  UpdateGeometry(&beside);
  f.segments.push_back(beside);
  const IntegrityOptions io;
  const SolutionSeparation s = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  EXPECT_EQ(s.twin_matches, 1);
  ASSERT_TRUE(std::isfinite(s.twin_shift_m));  // 7 free matches >= min_twin_free_matches
  EXPECT_FALSE(s.TwinsExceed(io)) << s.twin_shift_m;  // the right line: the pose stays put
}

}  // namespace
}  // namespace ulysse
