#include "core/tracking/m4_refine.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/base/stopwatch.h"
#include "core/tracking/m3_matching.h"

namespace ulysse {
namespace {

// Cells of a 4 x 4 grid over the image that the segment [a, b] passes through.
void MarkCells(const Camera& camera, const Vector2& a, const Vector2& b, std::array<bool, 16>* cells) {
  const double length = (b - a).norm();
  const int samples = std::max(2, static_cast<int>(length / 10.0));
  for (int i = 0; i <= samples; ++i) {
    const Vector2 p = a + (b - a) * (static_cast<double>(i) / samples);
    const int cx = static_cast<int>(std::floor(4.0 * p.x() / std::max(1, camera.width)));
    const int cy = static_cast<int>(std::floor(4.0 * p.y() / std::max(1, camera.height)));
    if (cx >= 0 && cx < 4 && cy >= 0 && cy < 4) (*cells)[cy * 4 + cx] = true;
  }
}

}  // namespace

M4RefineOptions MakeM4RefineOptions(const TrackerConfig& cfg, bool init, bool planar, const Vector3& up,
                                    double distance_scale) {
  M4RefineOptions o;
  o.match.max_distance_px = cfg.m4.max_distance_px;
  o.match.max_angle_deg = cfg.m4.max_angle_deg;
  o.match.min_length_px = cfg.m4.min_length_px;
  o.match.min_overlap_fraction = cfg.m4.min_overlap_fraction;
  o.match.check_gradient = cfg.m4.check_gradient && !init;
  o.match.face_border = cfg.face_border;
  o.match.max_gradient_angle_deg = cfg.m3.match.max_gradient_angle_deg;
  o.match.max_gradient_magnitude_ratio = cfg.m3.match.max_gradient_magnitude_ratio;
  o.loop.max_distance_px = cfg.m4.max_distance_px * distance_scale;
  o.loop.coarse_distance_scale = cfg.m4.coarse_distance_scale;
  o.loop.max_rounds = cfg.m4.max_rounds;
  o.loop.min_matches = std::max(3, cfg.status.min_matches_tracked);
  o.m2.max_iterations = cfg.m4.iterations_per_round;
  o.m2.loss = cfg.m4.loss;
  o.m2.loss_scale_px = cfg.m4.loss_scale_px;
  o.m2.planar = planar && cfg.m4.planar;
  o.m2.up = up;
  o.reject_residual_px = cfg.m4.reject_residual_px;
  o.reject_median_scale = cfg.m4.reject_median_scale;
  return o;
}

M4Outcome RefineM4(const FrameEvidence& ev, const Rigid3& world_from_cam_start, const M4RefineOptions& o) {
  const auto t0 = SteadyClock::now();
  M4Outcome e;
  const SiteModel& model = *ev.model;
  const Camera& camera = *ev.camera;
  std::vector<VisibleEdge> visible;
  const std::vector<int> band_partner = FindBandPartners(ev.segments, o.match.face_border);
  auto match = [&](const Rigid3& cam_from_world, double threshold) {
    M4MatchOptions m = o.match;
    m.max_distance_px = threshold;
    visible = VisibleEdges(model, camera, cam_from_world, o.visibility);
    return MatchM4(visible, ev.segments, ev.previous, m, band_partner, ev.previous_doubtful);
  };
  auto solve = [&](const std::vector<M4Match>& matches, const Rigid3& start, bool final_round) {
    std::vector<LineMatch> lines;
    lines.reserve(matches.size());
    for (const auto& m : matches) lines.push_back(m.match);
    LinePoseOptions m2 = o.m2;
    m2.compute_covariance = final_round;
    LinePoseSummary fit = EstimateLinePose(lines, camera, start, m2);
    // A few lines fitted at 2-3 px pull the pose where the prior, weighed
    // against 1 px, cannot hold it (corridor-600's far end, 4-6 matches: the
    // pose 5-13 cm off while the odometry was exact).
    if (final_round && m2.prior && static_cast<int>(lines.size()) < o.prior_noise_max_matches &&
        fit.cam_from_world.IsFinite() && fit.mean_error_px > m2.prior->pixel_sigma) {
      m2.prior->pixel_sigma = std::min(fit.mean_error_px, o.prior_max_pixel_sigma);
      LinePoseSummary again = EstimateLinePose(lines, camera, start, m2);
      if (again.cam_from_world.IsFinite()) fit = std::move(again);
    }
    return fit;
  };
  M4LoopResult r = RunM4Loop(world_from_cam_start.Inverse(), match, solve, o.loop);
  if (r.ok && o.reject_residual_px > 0 && r.summary.residuals_px.size() == r.matches.size() &&
      !r.matches.empty()) {
    std::vector<double> sorted = r.summary.residuals_px;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(o.reject_residual_px, o.reject_median_scale * sorted[sorted.size() / 2]);
    std::vector<M4Match> kept;
    for (size_t i = 0; i < r.matches.size(); ++i) {
      if (r.summary.residuals_px[i] <= limit) kept.push_back(r.matches[i]);
    }
    if (kept.size() < r.matches.size() && static_cast<int>(kept.size()) >= o.loop.min_matches) {
      r.summary = solve(kept, r.cam_from_world, true);
      if (r.summary.cam_from_world.IsFinite()) r.cam_from_world = r.summary.cam_from_world;
      r.matches = std::move(kept);
    }
  }
  e.rounds = r.rounds;
  // Distinct edges of `visible` with pieces of at least the matching length.
  auto count_visible = [&]() {
    std::vector<int> ids;
    for (const VisibleEdge& v : visible) {
      if ((v.p2 - v.p1).norm() >= o.match.min_length_px) ids.push_back(v.edge_id);
    }
    std::sort(ids.begin(), ids.end());
    return static_cast<int>(std::unique(ids.begin(), ids.end()) - ids.begin());
  };
  if (!r.ok || r.matches.empty() || !r.cam_from_world.IsFinite()) {
    e.failure = r.message.empty() ? "M4 found no pose" : r.message;
    e.visible = count_visible();  // what the stopping round's pose put in view
    e.failed_matches = r.counts.empty() ? 0 : r.counts.back();
  } else {
    e.valid = true;
    e.cam_from_world = r.cam_from_world;
    e.matches = std::move(r.matches);
    e.summary = std::move(r.summary);
    // What the image shows at the final pose, for the integrity figures.
    visible = VisibleEdges(model, camera, e.cam_from_world, o.visibility);
    std::array<bool, 16> seen_cells{}, matched_cells{};
    for (const VisibleEdge& v : visible) {
      const double length = (v.p2 - v.p1).norm();
      if (length < o.match.min_length_px) continue;
      e.visible_length_px += length;
      MarkCells(camera, v.p1, v.p2, &seen_cells);
    }
    e.visible = count_visible();
    for (size_t i = 0; i < e.matches.size(); ++i) {
      const M4Match& m = e.matches[i];
      const double residual = i < e.summary.residuals_px.size() ? e.summary.residuals_px[i] : 0.0;
      const Vector2 p1 = camera.ProjectIdeal(e.cam_from_world * m.match.P1);
      const Vector2 p2 = camera.ProjectIdeal(e.cam_from_world * m.match.P2);
      if (residual <= o.support_residual_px) e.support_px += CoveredLength(p1, p2, m.match.s1, m.match.s2);
      MarkCells(camera, m.match.s1, m.match.s2, &matched_cells);
    }
    e.coverage = e.visible > 0 ? std::min(1.0, static_cast<double>(e.matches.size()) / e.visible) : 0.0;
    const int seen = static_cast<int>(std::count(seen_cells.begin(), seen_cells.end(), true));
    int both = 0;
    for (int c = 0; c < 16; ++c) both += seen_cells[c] && matched_cells[c];
    e.spread = seen > 0 ? static_cast<double>(both) / seen : 0.0;
  }
  e.time_ms = MillisecondsSince(t0);
  return e;
}

}  // namespace ulysse
