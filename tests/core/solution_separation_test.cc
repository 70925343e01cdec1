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

SyntheticLineProblem Problem(unsigned seed = 7, int lines = 8, double pixel_noise = 0.3) {
  std::mt19937 rng(seed);
  SyntheticLineOptions o;
  o.num_lines = lines;
  o.pixel_noise = pixel_noise;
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

// A line 4 px beside segment `i` of `f`, unmatched: a stripe's other side.
void AddTwinBeside(Fit* f, size_t i) {
  Segment beside = f->segments[i];
  const Vector2 n(-beside.direction.y(), beside.direction.x());
  beside.p1 += 4 * n;
  beside.p2 += 4 * n;
  UpdateGeometry(&beside);
  f->segments.push_back(beside);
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
  AddTwinBeside(&f, 0);
  const IntegrityOptions io;
  const SolutionSeparation s = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  EXPECT_EQ(s.twin_matches, 1);
  ASSERT_TRUE(std::isfinite(s.twin_shift_m));  // 7 free matches >= min_twin_free_matches
  EXPECT_FALSE(s.TwinsExceed(io)) << s.twin_shift_m;  // the right line: the pose stays put
}

TEST(SolutionSeparation, APoseThatRestsOnTwinsWithTooFewOthersToRefitIsUnchecked) {
  const SyntheticLineProblem p = Problem();  // 8 lines
  const IntegrityOptions io;
  const int enough = io.min_twin_free_matches;
  ASSERT_LT(enough, 8);
  Fit f = FitOf(p, p.matches);
  // Twins beside all but `enough` matches: the refit runs and the right
  // lines hold.
  for (int i = 0; i < 8 - enough; ++i) AddTwinBeside(&f, i);
  const SolutionSeparation checked = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  EXPECT_EQ(checked.twin_matches, 8 - enough);
  EXPECT_EQ(checked.twin_free_matches, enough);
  ASSERT_TRUE(std::isfinite(checked.twin_shift_m));
  EXPECT_FALSE(checked.TwinsUnchecked(io));
  EXPECT_FALSE(checked.Exceeds(io)) << checked.twin_shift_m << " m, " << checked.leave_out_shift_m << " m";
  // One more: too few others to fit without them; nothing shows the pose
  // would stand without its twins, right as it is.
  AddTwinBeside(&f, 8 - enough);
  const SolutionSeparation unchecked = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  EXPECT_EQ(unchecked.twin_free_matches, enough - 1);
  EXPECT_TRUE(std::isnan(unchecked.twin_shift_m));
  EXPECT_TRUE(unchecked.TwinsUnchecked(io));
  EXPECT_TRUE(unchecked.Exceeds(io));
  const std::string why = TwinsUncheckedReason(unchecked, io);
  EXPECT_NE(why.find(std::to_string(9 - enough) + " matches"), std::string::npos) << why;
  // Without twins there is nothing to check.
  const Fit plain = FitOf(p, p.matches);
  EXPECT_FALSE(MeasureSolutionSeparation(plain.outcome, plain.segments, p.camera, {}, io, {}).TwinsUnchecked(io));
}

// The segment of `m` moved to where its edge projects at `cam_from_world`:
// each end goes to the point of the edge it shows at the truth.
LineMatch SeenFrom(const SyntheticLineProblem& p, LineMatch m, const Rigid3& cam_from_world) {
  for (Vector2* s : {&m.s1, &m.s2}) {
    double best_t = 0, best_d = 1e18;
    for (double t = -0.5; t <= 1.5; t += 1e-4) {
      const double d = (p.camera.ProjectIdeal(p.cam_from_world * (m.P1 + t * (m.P2 - m.P1))) - *s).norm();
      if (d < best_d) best_d = d, best_t = t;
    }
    *s = p.camera.ProjectIdeal(cam_from_world * (m.P1 + best_t * (m.P2 - m.P1)));
  }
  return m;
}

TEST(SolutionSeparation, TwoWrongMatchesThatPullTogetherAreFoundByLeavingOutPairs) {
  const SyntheticLineProblem p = Problem(11, 12, 0.2);
  // Two matches show their edges as seen from 12 cm aside (a pillar's foot
  // and its floor line matched to a tile joint): the fit leans towards
  // there, and each of them alone holds it.
  const Rigid3 aside = Rigid3(Eigen::Quaterniond::Identity(), Vector3(0.12, 0, 0)) * p.cam_from_world;
  std::vector<LineMatch> matches = p.matches;
  for (size_t i : {size_t{0}, size_t{1}}) matches[i] = SeenFrom(p, matches[i], aside);
  const Fit f = FitOf(p, matches);
  IntegrityOptions io;
  io.leave_out_pairs_among = 0;  // the tracker's default: no pairs
  const SolutionSeparation single = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  EXPECT_TRUE(std::isnan(single.pair_out_shift_m));
  io.leave_out_pairs_among = 6;
  const SolutionSeparation s = MeasureSolutionSeparation(f.outcome, f.segments, p.camera, {}, io, {});
  const double off = PositionDistance(f.outcome.cam_from_world.Inverse(), p.cam_from_world.Inverse());
  EXPECT_GT(off, 0.01) << "the two pull the fit this far off the truth";
  ASSERT_TRUE(std::isfinite(s.leave_out_shift_m));
  EXPECT_FALSE(s.LeaveOutExceeds(io)) << "one left out, the other holds: " << s.leave_out_shift_m << " m";
  ASSERT_TRUE(std::isfinite(s.pair_out_shift_m));
  EXPECT_TRUE(s.PairOutExceeds(io)) << s.pair_out_shift_m << " m, " << s.pair_out_shift_deg << " deg";
  EXPECT_TRUE(s.Exceeds(io));
  // The same lines all rightly matched: no pair moves the fit.
  const Fit right = FitOf(p, p.matches);
  const SolutionSeparation r = MeasureSolutionSeparation(right.outcome, right.segments, p.camera, {}, io, {});
  ASSERT_TRUE(std::isfinite(r.pair_out_shift_m));
  EXPECT_FALSE(r.Exceeds(io)) << r.pair_out_shift_m << " m, " << r.pair_out_shift_deg << " deg";
}

}  // namespace
}  // namespace ulysse
