#include "core/tracking/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "core/estimators/p3l.h"
#include "core/scene/visibility.h"
#include "core/tracking/accumulator.h"
#include "core/tracking/m3_matching.h"
#include "core/tracking/m4_matching.h"
#include "core/tracking/motion_params.h"

namespace ulysse {

const char* ToString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk: return "OK";
    case TrackStatus::kDegraded: return "DEGRADED";
    case TrackStatus::kLost: return "LOST";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string Format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

// Gray 8-bit view of any common image type; empty when the type is unusable.
cv::Mat ToGray8(const cv::Mat& image) {
  cv::Mat gray;
  if (image.empty()) return gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  } else if (image.channels() == 1) {
    gray = image;
  } else {
    return cv::Mat();
  }
  if (gray.depth() == CV_8U) return gray;
  cv::Mat out;
  if (gray.depth() == CV_16U) {
    gray.convertTo(out, CV_8U, 1.0 / 257.0);
  } else if (gray.depth() == CV_32F || gray.depth() == CV_64F) {
    cv::Mat finite;
    gray.convertTo(finite, CV_32F);
    cv::patchNaNs(finite, 0);
    finite.convertTo(out, CV_8U, 255.0);  // floats are taken as [0, 1]
  } else {
    gray.convertTo(out, CV_8U);
  }
  return out;
}

struct Evaluated {
  bool valid = false;            // a pose with >= min_matches_tracked matches came out
  std::string failure;           // why not valid
  Rigid3 cam_from_world;
  std::vector<M4Match> matches;
  LinePoseSummary summary;
  int rounds = 0;
  int visible = 0;
};

}  // namespace

Localizer::Localizer(std::shared_ptr<const SiteModel> model, Camera camera, TrackerConfig config,
                     MotionSpec motion)
    : model_(std::move(model)), camera_(camera), config_(std::move(config)), motion_(motion) {
  std::string error;
  std::unique_ptr<SegmentDetector> detector = MakeDetector(config_.detector, &error);
  if (detector) {
    detector_ = std::move(detector);
  } else {
    detector_error_ = error.empty() ? "unknown detector '" + config_.detector.name + "'" : error;
  }
}

std::optional<std::string> Localizer::Check() const {
  if (!model_) return std::string("no model");
  if (auto why = camera_.Validate()) return "camera: " + *why;
  if (!detector_) return detector_error_;
  return std::nullopt;
}

void Localizer::Reset(const Rigid3& world_from_cam) {
  state_.initialized = world_from_cam.IsFinite();
  state_.reset_pending = true;
  state_.world_from_cam = world_from_cam;
  state_.status = TrackStatus::kOk;
  state_.matched.clear();
  state_.last_odom_from_robot.reset();
  state_.last_motion = Rigid3();
  state_.consecutive_lost = 0;
}

StepResult Localizer::Step(const cv::Mat& image, const Odometry& odometry) {
  const Clock::time_point t_start = Clock::now();
  StepResult result;
  ++state_.steps;
  const TrackerConfig& cfg = config_;
  const bool planar = motion_.model == MotionModel::kPlanar;
  const double widen = state_.consecutive_lost > 0 ? cfg.m3.lost_bounds_scale : 1.0;
  const MotionBounds& bounds = planar ? cfg.m3.bounds : cfg.m3.free_bounds;
  std::vector<std::string> notes;  // non-fatal remarks that make a result DEGRADED

  // --- Prediction -------------------------------------------------------
  const Rigid3 previous = state_.world_from_cam;
  const bool init = state_.reset_pending;
  Rigid3 predicted = previous;
  std::optional<Rigid3> odom_now;
  {
    const bool odom_finite = odometry.pose.IsFinite();
    if (odometry.kind != Odometry::Kind::kNone && !odom_finite) {
      notes.push_back("odometry is not finite; predicted without it");
    }
    std::optional<Rigid3> robot_motion;  // prev_robot_from_robot
    if (odom_finite && odometry.kind == Odometry::Kind::kAbsolute) {
      odom_now = odometry.pose;
      if (state_.last_odom_from_robot) robot_motion = state_.last_odom_from_robot->Inverse() * odometry.pose;
    } else if (odom_finite && odometry.kind == Odometry::Kind::kRelative) {
      robot_motion = odometry.pose;
    }
    if (!init) {
      if (cfg.prediction == PredictionMode::kOdometry && robot_motion) {
        const Rigid3& rc = motion_.robot_from_cam;
        predicted = previous * (rc.Inverse() * *robot_motion * rc);
      } else if (cfg.prediction != PredictionMode::kStatic) {
        // Constant velocity, also the fallback of odometry mode on a frame without it.
        predicted = previous * state_.last_motion;
      }
    }
  }
  if (!predicted.IsFinite()) predicted = previous;
  // Absolute odometry is remembered even when the step fails, so that the next
  // prediction spans one frame; a non-finite one breaks the chain.
  auto remember_odometry = [&] {
    if (odometry.kind == Odometry::Kind::kAbsolute) {
      state_.last_odom_from_robot = odom_now;
    }
  };

  result.world_from_cam = predicted;
  result.attitude = AttitudeFromCamFromWorld(predicted.Inverse());
  auto lost = [&](const std::string& reason) {
    result.status = TrackStatus::kLost;
    result.reason = reason;
    result.world_from_cam = predicted;
    result.attitude = AttitudeFromCamFromWorld(predicted.Inverse());
    result.covariance = Matrix6::Zero();
    result.matched.clear();
    state_.world_from_cam = predicted;
    state_.status = TrackStatus::kLost;
    ++state_.consecutive_lost;
    remember_odometry();
    result.times.total_ms = MsSince(t_start);
    return result;
  };

  // --- Input checks -----------------------------------------------------
  if (auto why = Check()) return lost(*why);
  if (!state_.initialized) return lost("no initial pose: call Reset with the first pose");
  if (image.empty()) return lost("empty image");
  if (image.cols != camera_.width || image.rows != camera_.height) {
    return lost("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", the camera expects " + std::to_string(camera_.width) + "x" +
                std::to_string(camera_.height));
  }
  const cv::Mat gray = ToGray8(image);
  if (gray.empty()) return lost("unsupported image type (" + std::to_string(image.channels()) +
                                " channels)");

  // --- Detection --------------------------------------------------------
  const Clock::time_point t_detect = Clock::now();
  std::vector<Segment> segments = detector_->Detect(gray);
  MeasureGradients(gray, &segments);
  if (camera_.HasDistortion()) {
    for (Segment& s : segments) {
      s.p1 = camera_.Undistort(s.p1);
      s.p2 = camera_.Undistort(s.p2);
      UpdateGeometry(&s);
    }
  }
  result.segments = static_cast<int>(segments.size());
  result.times.detect_ms = MsSince(t_detect);
  if (segments.size() < 3) {
    return lost("only " + std::to_string(segments.size()) + " segments detected (blank or featureless image?)");
  }

  // --- Shared pieces ----------------------------------------------------
  std::map<int, Segment> previous_segments;
  for (const MatchedEdge& m : state_.matched) previous_segments[m.edge_id] = m.segment;

  VisibilityOptions vis_options;
  M4MatchOptions m4_match;
  m4_match.max_distance_px = cfg.m4.max_distance_px;
  m4_match.max_angle_deg = cfg.m4.max_angle_deg;
  m4_match.min_length_px = cfg.m4.min_length_px;
  m4_match.min_overlap_fraction = cfg.m4.min_overlap_fraction;
  m4_match.check_gradient = cfg.m4.check_gradient && !init;
  m4_match.max_gradient_angle_deg = cfg.m3.match.max_gradient_angle_deg;
  m4_match.max_gradient_magnitude_ratio = cfg.m3.match.max_gradient_magnitude_ratio;

  LinePoseOptions m2;
  m2.max_iterations = cfg.m4.iterations_per_round;
  m2.loss = cfg.m4.loss;
  m2.loss_scale_px = cfg.m4.loss_scale_px;
  m2.planar = planar && cfg.m4.planar && !init;
  m2.up = motion_.up;

  double m4_ms = 0;
  auto run_m4 = [&](const Rigid3& world_from_cam_start, double distance_scale) {
    const Clock::time_point t = Clock::now();
    Evaluated e;
    M4LoopOptions loop;
    loop.max_distance_px = cfg.m4.max_distance_px * distance_scale;
    loop.coarse_distance_scale = cfg.m4.coarse_distance_scale;
    loop.max_rounds = cfg.m4.max_rounds;
    loop.min_matches = std::max(3, cfg.status.min_matches_tracked);
    int visible_count = 0;
    auto match = [&](const Rigid3& cam_from_world, double threshold) {
      M4MatchOptions o = m4_match;
      o.max_distance_px = threshold;
      const std::vector<VisibleEdge> visible = VisibleEdges(*model_, camera_, cam_from_world, vis_options);
      std::vector<int> ids;
      for (const auto& v : visible) ids.push_back(v.edge_id);
      std::sort(ids.begin(), ids.end());
      visible_count = static_cast<int>(std::unique(ids.begin(), ids.end()) - ids.begin());
      return MatchM4(visible, segments, previous_segments, o);
    };
    auto solve = [&](const std::vector<M4Match>& matches, const Rigid3& start, bool final_round) {
      std::vector<LineMatch> lines;
      lines.reserve(matches.size());
      for (const auto& m : matches) lines.push_back(m.match);
      LinePoseOptions o = m2;
      o.compute_covariance = final_round;
      return EstimateLinePose(lines, camera_, start, o);
    };
    M4LoopResult r = RunM4Loop(world_from_cam_start.Inverse(), match, solve, loop);
    if (r.ok && cfg.m4.reject_residual_px > 0 &&
        r.summary.residuals_px.size() == r.matches.size() && !r.matches.empty()) {
      std::vector<double> sorted = r.summary.residuals_px;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double limit =
          std::max(cfg.m4.reject_residual_px, cfg.m4.reject_median_scale * sorted[sorted.size() / 2]);
      std::vector<M4Match> kept;
      for (size_t i = 0; i < r.matches.size(); ++i) {
        if (r.summary.residuals_px[i] <= limit) kept.push_back(r.matches[i]);
      }
      if (kept.size() < r.matches.size() && static_cast<int>(kept.size()) >= loop.min_matches) {
        r.summary = solve(kept, r.cam_from_world, true);
        if (r.summary.cam_from_world.IsFinite()) r.cam_from_world = r.summary.cam_from_world;
        r.matches = std::move(kept);
      }
    }
    e.rounds = r.rounds;
    e.visible = visible_count;
    if (!r.ok || r.matches.empty() || !r.cam_from_world.IsFinite()) {
      e.failure = r.message.empty() ? "M4 found no pose" : r.message;
    } else {
      e.valid = true;
      e.cam_from_world = r.cam_from_world;
      e.matches = r.matches;
      e.summary = r.summary;
    }
    m4_ms += MsSince(t);
    return e;
  };

  // How an M4 outcome stands against the status thresholds and the bounds.
  struct Judgement {
    TrackStatus status = TrackStatus::kLost;
    std::string reason;
  };
  auto judge = [&](const Evaluated& e) {
    Judgement j;
    if (!e.valid) {
      j.reason = e.failure;
      return j;
    }
    const int n = static_cast<int>(e.matches.size());
    const double err = e.summary.mean_error_px;
    if (!std::isfinite(err)) {
      j.reason = "M2 error is not finite";
      return j;
    }
    if (!init) {
      std::string why;
      const MotionParams mp =
          DecomposeMotion(previous, e.cam_from_world.Inverse(), motion_.model, motion_.up);
      if (!WithinBounds(mp, bounds, widen, &why)) {
        j.reason = "motion out of bounds: " + why;
        return j;
      }
    }
    if (n < cfg.status.min_matches_tracked || err > cfg.status.max_error_tracked_px) {
      j.reason = std::to_string(n) + " matches, mean error " + Format("%.2f px", err) +
                 (err > cfg.status.max_error_tracked_px
                      ? Format(" > %.2f", cfg.status.max_error_tracked_px)
                      : " (need " + std::to_string(cfg.status.min_matches_tracked) + " matches)");
      return j;
    }
    // "Few" matches: below min_matches_ok, unless most visible edges matched
    // (a small object shows few edges at all).
    const bool few = n < cfg.status.min_matches_ok && n < cfg.status.min_matched_fraction_ok * e.visible;
    if (few || err > cfg.status.max_error_ok_px) {
      j.status = TrackStatus::kDegraded;
      j.reason = std::to_string(n) + " matches of " + std::to_string(e.visible) +
                 " visible edges, mean error " + Format("%.2f px", err) +
                 (err > cfg.status.max_error_ok_px ? Format(" > %.2f", cfg.status.max_error_ok_px)
                                                   : std::string(""));
      return j;
    }
    j.status = TrackStatus::kOk;
    return j;
  };

  // --- M3: candidates, triplets, M1, filters, vote ------------------------
  auto run_m3 = [&](std::optional<Rigid3>* peak_pose) {
    const Clock::time_point t = Clock::now();
    const Rigid3 cam_from_world_pred = predicted.Inverse();
    const std::vector<VisibleEdge> visible = VisibleEdges(*model_, camera_, cam_from_world_pred, vis_options);
    std::vector<PreviousMatch> prev;
    for (const MatchedEdge& m : state_.matched) prev.push_back({m.edge_id, m.segment});
    std::vector<std::vector<M3Candidate>> cands = FindM3Candidates(visible, segments, prev, cfg.m3.match);
    if (static_cast<int>(cands.size()) > cfg.m3.max_edges) cands.resize(cfg.m3.max_edges);
    for (const auto& c : cands) result.m3_candidates += static_cast<int>(c.size());

    // Translation cells scale with the scene (see bin_translation_depth_fraction).
    double bin_t = cfg.m3.bin_translation_m;
    if (cfg.m3.bin_translation_depth_fraction > 0 && !visible.empty()) {
      std::vector<double> depths;
      for (const auto& v : visible) {
        depths.push_back((cam_from_world_pred * v.P1).z());
        depths.push_back((cam_from_world_pred * v.P2).z());
      }
      std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
      const double median = depths[depths.size() / 2];
      if (median > 0) bin_t = std::min(bin_t, cfg.m3.bin_translation_depth_fraction * median);
    }
    const double ba = cfg.m3.bin_angle_deg;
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
    for (int a = 0; a < ne; ++a) {
      dir[a] = (cands[a].front().match.P2 - cands[a].front().match.P1).normalized();
    }
    const double sin_min = std::sin(Deg2Rad(cfg.m3.min_line_angle_deg));
    auto parallel = [&](int a, int b) { return dir[a].cross(dir[b]).norm() < sin_min; };
    for (int a = 0; a < ne; ++a)
      for (int b = a + 1; b < ne; ++b) {
        for (int c = b + 1; c < ne; ++c) {
          if (parallel(a, b) && parallel(a, c)) continue;
          for (const auto& ca : cands[a])
            for (const auto& cb : cands[b])
              for (const auto& cc : cands[c])
                triplets.push_back({{&ca, &cb, &cc}, ca.score + cb.score + cc.score});
        }
      }
    std::sort(triplets.begin(), triplets.end(),
              [](const Triplet& x, const Triplet& y) { return x.score > y.score; });

    P3LFilterOptions filters;
    std::vector<Rigid3> solutions;
    std::vector<Rigid3> voted;  // world_from_cam of each vote, by tag
    int solved = 0;
    for (const Triplet& tr : triplets) {
      if (solved >= cfg.m3.max_triplets) break;
      std::array<LineMatch, 3> lines{tr.c[0]->match, tr.c[1]->match, tr.c[2]->match};
      // Degenerate: a segment used twice, or image lines (nearly) concurrent,
      // which leaves the translation undetermined (three edges of a corner).
      if (tr.c[0]->segment_index == tr.c[1]->segment_index ||
          tr.c[0]->segment_index == tr.c[2]->segment_index ||
          tr.c[1]->segment_index == tr.c[2]->segment_index) {
        continue;
      }
      const P3LProblem problem = MakeP3LProblem(camera_, lines);
      const double triple = std::abs(problem.plane_normals[0].dot(
          problem.plane_normals[1].cross(problem.plane_normals[2])));
      if (triple < cfg.m3.min_plane_triple_product) continue;
      ++solved;
      const int n = SolveP3L(problem, &solutions);
      if (n <= 0) continue;
      for (const Rigid3& cam_from_world : solutions) {
        if (!cam_from_world.IsFinite()) continue;
        if (!PassesP3LFilters(camera_, cam_from_world, lines, filters)) continue;
        const Rigid3 world_from_cam = cam_from_world.Inverse();
        const MotionParams from_prev = DecomposeMotion(previous, world_from_cam, motion_.model, motion_.up);
        if (!WithinBounds(from_prev, bounds, widen)) continue;
        const MotionParams from_pred = DecomposeMotion(predicted, world_from_cam, motion_.model, motion_.up);
        if (acc.Add(from_pred.AsArray(), static_cast<int>(voted.size()))) {
          voted.push_back(world_from_cam);
          ++result.m3_solutions;
        }
      }
      if (solved % 8 == 0 && acc.HasClearPeak(cfg.m3.early_stop_votes, cfg.m3.early_stop_ratio)) break;
    }
    result.m3_triplets = solved;
    const PoseAccumulator::Peak peak = acc.FindPeak();
    if (peak.valid) {
      result.accumulator_peak = peak.votes;
      MotionParams p;
      p.rx_deg = peak.mean[0];
      p.ry_deg = peak.mean[1];
      p.rz_deg = peak.mean[2];
      p.tx = peak.mean[3];
      p.ty = peak.mean[4];
      p.tz = peak.mean[5];
      *peak_pose = ComposeMotion(predicted, p, motion_.model, motion_.up);
    }
    result.times.m3_ms += MsSince(t);
  };

  // --- Strategy -----------------------------------------------------------
  Evaluated chosen;
  Judgement verdict;
  if (init) {
    result.path = "init";
    chosen = run_m4(previous, 1.0);
    verdict = judge(chosen);
  } else {
    const bool prediction_first = cfg.strategy == "prediction-first";
    bool done = false;
    Evaluated from_prediction;
    Judgement pred_verdict;
    if (prediction_first) {
      from_prediction = run_m4(predicted, widen);
      pred_verdict = judge(from_prediction);
      if (pred_verdict.status == TrackStatus::kOk) {
        chosen = from_prediction;
        verdict = pred_verdict;
        result.path = "prediction";
        done = true;
      }
    }
    if (!done) {
      std::optional<Rigid3> peak_pose;
      run_m3(&peak_pose);
      result.path = prediction_first ? "prediction+m3" : "m3";
      Evaluated from_m3;
      Judgement m3_verdict;
      if (peak_pose) {
        from_m3 = run_m4(*peak_pose, widen);
        m3_verdict = judge(from_m3);
      } else {
        m3_verdict.reason = "M3: no consistent M1 solution (" + std::to_string(result.m3_candidates) +
                            " candidates, " + std::to_string(result.m3_triplets) + " triplets)";
      }
      if (!prediction_first) {  // the paper's path; M4 from the prediction only as a fallback
        if (m3_verdict.status == TrackStatus::kLost) {
          from_prediction = run_m4(predicted, widen);
          pred_verdict = judge(from_prediction);
        }
      }
      // The better of the two outcomes: status first, then matches, then error.
      auto rank = [](const Judgement& j, const Evaluated& e) {
        const int s = j.status == TrackStatus::kOk ? 2 : j.status == TrackStatus::kDegraded ? 1 : 0;
        return std::make_tuple(s, static_cast<int>(e.matches.size()), -e.summary.mean_error_px);
      };
      const bool m3_ran_m4 = peak_pose.has_value();
      const bool pred_ran = prediction_first || m3_verdict.status == TrackStatus::kLost;
      if (m3_ran_m4 && (!pred_ran || rank(m3_verdict, from_m3) >= rank(pred_verdict, from_prediction))) {
        chosen = from_m3;
        verdict = m3_verdict;
      } else {
        chosen = from_prediction;
        verdict = pred_verdict;
        if (!prediction_first) result.path = "m3+prediction";
        if (verdict.status == TrackStatus::kLost && !m3_verdict.reason.empty()) {
          verdict.reason = m3_verdict.reason + "; from the prediction: " + pred_verdict.reason;
        }
      }
    }
  }
  result.times.m4_ms = m4_ms;
  result.m4_rounds = chosen.rounds;

  if (verdict.status == TrackStatus::kLost) {
    return lost(verdict.reason.empty() ? "no consistent pose" : verdict.reason);
  }

  // --- Success: fill the result and the state ------------------------------
  const Rigid3 world_from_cam = chosen.cam_from_world.Inverse();
  result.status = verdict.status;
  result.reason = verdict.reason;
  if (!notes.empty()) {
    for (const auto& n : notes) result.reason += (result.reason.empty() ? "" : "; ") + n;
    if (result.status == TrackStatus::kOk) result.status = TrackStatus::kDegraded;
  }
  result.world_from_cam = world_from_cam;
  result.attitude = AttitudeFromCamFromWorld(chosen.cam_from_world);
  if (chosen.summary.covariance_valid) result.covariance = chosen.summary.covariance;
  result.mean_error_px = chosen.summary.mean_error_px;
  result.visible_edges = chosen.visible;
  for (size_t i = 0; i < chosen.matches.size(); ++i) {
    const M4Match& m = chosen.matches[i];
    MatchedEdge e;
    e.edge_id = m.edge_id;
    if (m.edge_id >= 0 && m.edge_id < static_cast<int>(model_->edges.size())) {
      e.point_i = model_->edges[m.edge_id].v1;
      e.point_j = model_->edges[m.edge_id].v2;
    }
    e.segment = segments[m.segment_index];
    e.residual_px = i < chosen.summary.residuals_px.size() ? chosen.summary.residuals_px[i] : 0.0;
    result.matched.push_back(e);
  }
  state_.last_motion = init ? Rigid3() : previous.Inverse() * world_from_cam;
  state_.world_from_cam = world_from_cam;
  state_.matched = result.matched;
  state_.status = result.status;
  state_.consecutive_lost = 0;
  state_.reset_pending = false;
  remember_odometry();
  result.times.total_ms = MsSince(t_start);
  return result;
}

}  // namespace ulysse
