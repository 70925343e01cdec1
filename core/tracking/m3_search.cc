#include "core/tracking/m3_search.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/base/stopwatch.h"
#include "core/estimators/p3l.h"
#include "core/scene/visibility.h"
#include "core/tracking/accumulator.h"
#include "core/tracking/motion_params.h"

namespace ulysse {

M3SearchResult SearchM3(const FrameEvidence& ev, const std::vector<PreviousMatch>& prev, const Rigid3& previous,
                        const Rigid3& predicted, MotionModel motion, const Vector3& up, const M3Options& cfg,
                        double widen) {
  const auto t0 = SteadyClock::now();
  M3SearchResult result;
  const Camera& camera = *ev.camera;
  const bool planar = motion == MotionModel::kPlanar;
  const MotionBounds& bounds = planar ? cfg.bounds : cfg.free_bounds;
  const Rigid3 cam_from_world_pred = predicted.Inverse();
  const std::vector<VisibleEdge> visible = VisibleEdges(*ev.model, camera, cam_from_world_pred);
  std::vector<std::vector<M3Candidate>> cands = FindM3Candidates(visible, ev.segments, prev, cfg.match);
  if (static_cast<int>(cands.size()) > cfg.max_edges) cands.resize(cfg.max_edges);
  for (const auto& c : cands) result.candidates += static_cast<int>(c.size());

  // Translation cells scale with the scene (see bin_translation_depth_fraction).
  double bin_t = cfg.bin_translation_m;
  if (cfg.bin_translation_depth_fraction > 0 && !visible.empty()) {
    std::vector<double> depths;
    for (const auto& v : visible) {
      depths.push_back((cam_from_world_pred * v.P1).z());
      depths.push_back((cam_from_world_pred * v.P2).z());
    }
    std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
    const double median = depths[depths.size() / 2];
    if (median > 0) bin_t = std::min(bin_t, cfg.bin_translation_depth_fraction * median);
  }
  const double ba = cfg.bin_angle_deg;
  PoseAccumulator acc(planar ? std::vector<int>{1, 3, 5} : std::vector<int>{0, 1, 2, 3, 4, 5},
                      {ba, ba, ba, bin_t, bin_t, bin_t});

  // Triplets of distinct edges and their candidates, best total score first.
  struct Triplet {
    std::array<const M3Candidate*, 3> c;
    double score;
  };
  std::vector<Triplet> triplets;
  const int ne = static_cast<int>(cands.size());
  // M1 is degenerate only when all three model lines are parallel (one
  // parallel pair has its own closed form): skip those edge triplets before
  // expanding their candidates.
  std::vector<Vector3> dir(ne);
  for (int a = 0; a < ne; ++a) dir[a] = (cands[a].front().match.P2 - cands[a].front().match.P1).normalized();
  const double sin_min = std::sin(Deg2Rad(cfg.min_line_angle_deg));
  auto parallel = [&](int a, int b) { return dir[a].cross(dir[b]).norm() < sin_min; };
  for (int a = 0; a < ne; ++a)
    for (int b = a + 1; b < ne; ++b)
      for (int c = b + 1; c < ne; ++c) {
        if (parallel(a, b) && parallel(a, c)) continue;
        for (const auto& ca : cands[a])
          for (const auto& cb : cands[b])
            for (const auto& cc : cands[c]) triplets.push_back({{&ca, &cb, &cc}, ca.score + cb.score + cc.score});
      }
  std::sort(triplets.begin(), triplets.end(), [](const Triplet& x, const Triplet& y) { return x.score > y.score; });

  P3LFilterOptions filters;
  std::vector<Rigid3> solutions;
  int solved = 0;
  for (const Triplet& tr : triplets) {
    if (solved >= cfg.max_triplets) break;
    std::array<LineMatch, 3> lines{tr.c[0]->match, tr.c[1]->match, tr.c[2]->match};
    // Degenerate: a segment used twice, or image lines (nearly) concurrent,
    // which leaves the translation undetermined (three edges of a corner).
    if (tr.c[0]->segment_index == tr.c[1]->segment_index || tr.c[0]->segment_index == tr.c[2]->segment_index ||
        tr.c[1]->segment_index == tr.c[2]->segment_index) {
      continue;
    }
    const P3LProblem problem = MakeP3LProblem(camera, lines);
    const double triple =
        std::abs(problem.plane_normals[0].dot(problem.plane_normals[1].cross(problem.plane_normals[2])));
    if (triple < cfg.min_plane_triple_product) continue;
    ++solved;
    if (SolveP3L(problem, &solutions) <= 0) continue;
    for (const Rigid3& cam_from_world : solutions) {
      if (!cam_from_world.IsFinite()) continue;
      if (!PassesP3LFilters(camera, cam_from_world, lines, filters)) continue;
      const Rigid3 world_from_cam = cam_from_world.Inverse();
      if (!WithinBounds(DecomposeMotion(previous, world_from_cam, motion, up), bounds, widen)) continue;
      if (acc.Add(DecomposeMotion(predicted, world_from_cam, motion, up).AsArray(), result.solutions)) {
        ++result.solutions;
      }
    }
    if (solved % 8 == 0 && acc.HasClearPeak(cfg.early_stop_votes, cfg.early_stop_ratio)) break;
  }
  result.triplets = solved;
  const PoseAccumulator::Peak peak = acc.FindPeak();
  auto pose_of = [&](const std::array<double, 6>& m) {
    MotionParams p;
    p.rx_deg = m[0];
    p.ry_deg = m[1];
    p.rz_deg = m[2];
    p.tx = m[3];
    p.ty = m[4];
    p.tz = m[5];
    return ComposeMotion(predicted, p, motion, up);
  };
  if (peak.valid) {
    result.peak_votes = peak.votes;
    result.peak = pose_of(peak.mean);
    if (peak.runner_up > 0) {
      result.runner_up_votes = peak.runner_up;
      result.runner_up = pose_of(peak.runner_up_mean);
    }
  }
  result.time_ms = MillisecondsSince(t0);
  return result;
}

}  // namespace ulysse
