// The tracker state a session stores: what an ambiguous relocalization's
// candidates have gathered survives the store (a restart, a failover) intact.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/features/detector_util.h"
#include "server/convert.h"

namespace ulysse::server {
namespace {

TEST(StateConvert, CandidatesKeepTheirEvidenceAndLeads) {
  LocalizerState state;
  state.initialized = true;
  state.filter.valid = true;
  state.filter.covariance = Matrix6::Identity() * 1e-4;
  state.filter.translation_information = state.filter.rotation_information = 1;
  PoseCandidate a;
  a.world_from_cam = Rigid3(Eigen::Quaterniond::Identity(), Vector3(1, 2, 3));
  a.log_evidence = -0.4;
  a.frames = 3;
  a.misses = 1;
  a.leads = 2;
  a.translation_scale = 1.25;
  a.rotation_scale = 0.9;
  PoseCandidate b = a;
  b.world_from_cam = Rigid3(Eigen::Quaterniond::Identity(), Vector3(-4, 0, 5));
  b.leads = 0;
  state.candidates = {a, b};
  state.candidates_complete = true;
  state.unverified_remaining = 1;
  state.doubted_remaining = 2;
  state.relocalized_doubted_remaining = 1;
  state.coasted_frames = 4;
  state.weakly_refused = true;
  state.separation_doubt = true;
  MatchedEdge trusted;
  trusted.edge_id = 4;
  trusted.segment = MakeSegment({10, 20}, {110, 20});
  MatchedEdge doubtful = trusted;
  doubtful.edge_id = 9;
  doubtful.polarity_doubtful = true;
  state.matched = {trusted, doubtful};

  internal::LocalizerState stored;
  FromLocalizerState(state, &stored);
  LocalizerState back;
  std::string error;
  ASSERT_TRUE(ToLocalizerState(stored, &back, &error)) << error;
  ASSERT_EQ(back.candidates.size(), 2u);
  EXPECT_TRUE(back.candidates_complete);
  EXPECT_EQ(back.unverified_remaining, 1);
  EXPECT_EQ(back.doubted_remaining, 2);
  EXPECT_EQ(back.relocalized_doubted_remaining, 1);
  EXPECT_EQ(back.coasted_frames, 4);
  EXPECT_TRUE(back.weakly_refused) << "a stored session goes on with its stretch on the odometry alone";
  EXPECT_TRUE(back.separation_doubt) << "a stored session still needs its third passing frame";
  ASSERT_EQ(back.matched.size(), 2u);
  EXPECT_FALSE(back.matched[0].polarity_doubtful);
  EXPECT_TRUE(back.matched[1].polarity_doubtful) << "a doubtful match is not spared by the band test after a restart";
  for (size_t i = 0; i < 2; ++i) {
    const PoseCandidate& in = state.candidates[i];
    const PoseCandidate& out = back.candidates[i];
    EXPECT_NEAR((out.world_from_cam.translation - in.world_from_cam.translation).norm(), 0, 1e-12);
    EXPECT_DOUBLE_EQ(out.log_evidence, in.log_evidence);
    EXPECT_EQ(out.frames, in.frames);
    EXPECT_EQ(out.misses, in.misses);
    EXPECT_EQ(out.leads, in.leads);
    EXPECT_DOUBLE_EQ(out.translation_scale, in.translation_scale) << "a stored candidate keeps to its scales";
    EXPECT_DOUBLE_EQ(out.rotation_scale, in.rotation_scale);
  }
  // A set cut short stays so.
  state.candidates_complete = false;
  FromLocalizerState(state, &stored);
  ASSERT_TRUE(ToLocalizerState(stored, &back, &error)) << error;
  EXPECT_FALSE(back.candidates_complete);
}

// The integrity figures a Localization carries are those that decided the
// step: counts and figures read back as they were, an unset figure absent.
TEST(StateConvert, IntegrityFiguresReadBackAsTheyWere) {
  StepResult step;
  step.status = TrackStatus::kOk;
  IntegrityFigures& f = step.integrity;
  f.fused = true;
  f.from_odometry = true;
  f.innovation_sigma = 1.5;
  f.odometry_scale = 0.667;
  f.twin_matches = 3;
  f.leave_out_shift_m = 0.004;
  f.scale_search_starts = 26;
  v1::Localization out;
  FromStepResult(step, &out);
  EXPECT_EQ(out.integrity().scale_search_starts(), 26);
  const IntegrityFigures back = ToIntegrityFigures(out.integrity());
  EXPECT_TRUE(back.fused);
  EXPECT_TRUE(back.from_odometry);
  EXPECT_DOUBLE_EQ(back.innovation_sigma, 1.5);
  EXPECT_DOUBLE_EQ(back.odometry_scale, 0.667);
  EXPECT_EQ(back.twin_matches, 3);
  EXPECT_DOUBLE_EQ(back.leave_out_shift_m, 0.004);
  EXPECT_EQ(back.scale_search_starts, 26);
  EXPECT_FALSE(out.integrity().has_rival_ratio()) << "an unset figure is absent";
  EXPECT_TRUE(std::isnan(back.rival_ratio));
}

}  // namespace
}  // namespace ulysse::server
