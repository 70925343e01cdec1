// `ulysse track`: runs the Localizer over a sequence, frame by frame: a table,
// a summary, and on request a TUM trajectory, a JSON report, overlays and a
// top-view plot. With ground truth it scores every frame.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "client/cli/cli_util.h"
#include "client/cli/result_json.h"
#include "client/cli/commands.h"
#include "core/base/error.h"
#include "core/base/statistics.h"
#include "core/estimators/correspondence_matches.h"
#include "core/estimators/initial_pose.h"
#include "core/io/sequence.h"
#include "core/io/trajectory_eval.h"
#include "core/tracking/integrity_text.h"
#include "core/tracking/localizer.h"
#include "core/viz/overlay.h"
#include "core/viz/trajectory_plot.h"

namespace ulysse::cli {
namespace {

struct TrackOptions {
  std::string sequence;
  std::string config;
  std::string out;
  std::string report;
  std::string overlays;
  std::string plot;
  int stride = 1;
  bool no_odometry = false;
  std::string detector;
  double max_t = 0.05;
  double max_r = 1.0;
  bool print_config = false;
  bool quiet = false;
  std::string init = "auto";
};

std::string Bar(int done, int total) {
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] " +
         std::to_string(done) + "/" + std::to_string(total);
}

int RunTrack(const TrackOptions& o) {
  TrackerConfig config;
  if (!o.config.empty()) config = LoadTrackerConfig(o.config);
  if (!o.detector.empty()) config.detector.name = o.detector;
  if (o.print_config) {
    std::fputs(TrackerConfigToYaml(config).c_str(), stdout);
    return kExitOk;
  }
  if (o.sequence.empty()) {
    std::fprintf(stderr, "ulysse track: --sequence is required\n");
    return kExitBadInput;
  }
  if (o.stride < 1) {
    std::fprintf(stderr, "ulysse track: --stride must be >= 1\n");
    return kExitBadInput;
  }
  const Sequence seq = LoadSequence(o.sequence);
  if (seq.frames.empty()) throw Error(o.sequence + ": the sequence has no frames");
  const bool use_odometry = !o.no_odometry && !seq.odometry.empty();
  if (!use_odometry && config.prediction == PredictionMode::kOdometry) {
    config.prediction = PredictionMode::kConstantVelocity;
  }

  // First pose: given, from the first frame's correspondences (M1 + M2), or
  // found by global localization from the first frames.
  Rigid3 initial;
  std::string initial_from;
  if (o.init != "pose" && o.init != "correspondences" && o.init != "auto" && o.init != "global") {
    throw Error("--init must be auto, pose, correspondences or global, got '" + o.init + "'");
  }
  if (o.init == "pose" && !seq.initial_world_from_cam) {
    throw Error(o.sequence + ": --init pose but the manifest has no initial_pose");
  }
  if (o.init == "correspondences" && seq.initial_correspondences.size() < 3) {
    throw Error(o.sequence + ": --init correspondences but fewer than 3 initial_correspondences");
  }
  if (o.init == "global") {
    initial_from = "global localization";
  } else if (seq.initial_world_from_cam && o.init != "correspondences") {
    initial = *seq.initial_world_from_cam;
    initial_from = "initial_pose";
  } else if (seq.initial_correspondences.size() >= 3) {
    const auto matches = MatchesFromCorrespondences(seq.model, seq.camera, seq.initial_correspondences);
    const InitialPoseResult init = EstimateInitialPose(matches, seq.camera);
    if (!init.ok) throw Error(o.sequence + ": no initial pose from the correspondences: " + init.message);
    initial = init.refined.cam_from_world.Inverse();
    initial_from = "correspondences (M1 + M2)";
  } else {
    throw Error(o.sequence + ": no initial_pose and fewer than 3 initial correspondences (try --init global)");
  }

  MotionSpec motion;
  motion.model = seq.motion;
  motion.up = seq.up;
  auto model = std::make_shared<const SiteModel>(seq.model);
  Localizer localizer(model, seq.camera, config, motion);
  if (auto why = localizer.Check()) throw Error(*why);
  if (const std::optional<CameraLevel> level = CameraLevelOfSequence(seq)) localizer.SetCameraLevel(*level);
  if (o.init == "global") {
    localizer.ResetGlobal();
  } else {
    localizer.Reset(initial);
  }

  const bool has_gt = !seq.groundtruth.empty();
  const bool tty = isatty(fileno(stderr)) && !o.quiet;
  std::vector<size_t> indices;
  for (size_t i = 0; i < seq.frames.size(); i += o.stride) indices.push_back(i);

  std::printf("sequence %s: %zu frames (stride %d: %zu processed), model %s (%zu edges), %s motion, "
              "prediction %s, detector %s, first pose from %s\n",
              o.sequence.c_str(), seq.frames.size(), o.stride, indices.size(),
              seq.model.name.c_str(), seq.model.edges.size(),
              seq.motion == MotionModel::kPlanar ? "planar" : "free",
              use_odometry ? "odometry" : (config.prediction == PredictionMode::kStatic ? "static" : "constant velocity"),
              config.detector.name.c_str(), initial_from.c_str());
  std::printf("%5s %10s %-8s %4s %7s %-13s %7s %7s %7s %7s", "frame", "time", "status", "match",
              "err_px", "path", "det_ms", "m3_ms", "m4_ms", "tot_ms");
  if (has_gt) std::printf(" %8s %7s %8s", "t_cm", "r_deg", "obj_mm");
  std::printf("\n");

  std::vector<StampedPose> estimate;
  nlohmann::json frames_json = nlohmann::json::array();
  std::vector<double> t_detect, t_m3, t_m4, t_total, t_err, r_err, obj_err;
  int counts[3] = {0, 0, 0};
  int success = 0, scored = 0;
  std::vector<Vector3> est_track, gt_track, odom_track;
  std::optional<Rigid3> odom_align;  // world_from_odom, at the first processed frame

  if (!o.overlays.empty()) std::filesystem::create_directories(o.overlays);

  for (size_t k = 0; k < indices.size(); ++k) {
    const FrameRef& frame = seq.frames[indices[k]];
    cv::Mat image = cv::imread(frame.path.string(), cv::IMREAD_GRAYSCALE);  // empty: LOST, goes on
    Odometry odometry = Odometry::None();
    const StampedPose* odom = use_odometry ? FindNearestPose(seq.odometry, frame.timestamp) : nullptr;
    if (odom) odometry = Odometry::Absolute(odom->pose);
    const StepResult r = localizer.Step(image, odometry, frame.timestamp);
    counts[static_cast<int>(r.status)]++;
    estimate.push_back({frame.timestamp, r.world_from_cam});
    est_track.push_back(r.world_from_cam.translation);
    if (odom) {
      if (!odom_align) odom_align = r.world_from_cam * odom->pose.Inverse();
      odom_track.push_back((*odom_align * odom->pose).translation);
    }
    t_detect.push_back(r.times.detect_ms);
    t_m3.push_back(r.times.m3_ms);
    t_m4.push_back(r.times.m4_ms);
    t_total.push_back(r.times.detect_ms + r.times.m3_ms + r.times.m4_ms);

    std::optional<double> te, re, oe;
    bool ok_frame = false;
    if (const StampedPose* gt = has_gt ? FindNearestPose(seq.groundtruth, frame.timestamp) : nullptr) {
      gt_track.push_back(gt->pose.translation);
      te = PositionDistance(r.world_from_cam, gt->pose);
      re = RotationDistanceDeg(r.world_from_cam, gt->pose);
      // The object's translation in the camera frame (ViSP's figure).
      oe = (r.world_from_cam.Inverse().translation - gt->pose.Inverse().translation).norm();
      if (std::isfinite(*te) && std::isfinite(*re)) {
        t_err.push_back(*te);
        r_err.push_back(*re);
        obj_err.push_back(*oe);
      }
      ok_frame = *te <= o.max_t && *re <= o.max_r;
      success += ok_frame;
      ++scored;
    }

    char line[256];
    std::snprintf(line, sizeof line, "%5zu %10.4f %-8s %4zu %7.3f %-13s %7.2f %7.2f %7.2f %7.2f",
                  indices[k] + 1, frame.timestamp, ToString(r.status), r.matched.size(),
                  r.mean_error_px, r.path.c_str(), r.times.detect_ms, r.times.m3_ms,
                  r.times.m4_ms, r.times.total_ms);
    std::string row = line;
    if (te) {
      std::snprintf(line, sizeof line, " %8.3f %7.3f %8.3f", *te * 100, *re, *oe * 1000);
      row += line;
    }
    if (!r.reason.empty()) row += "  " + r.reason;
    if (tty) std::fprintf(stderr, "\r\033[K");
    std::printf("%s\n", row.c_str());
    std::fflush(stdout);
    if (tty) std::fprintf(stderr, "%s", Bar(static_cast<int>(k + 1), static_cast<int>(indices.size())).c_str());

    nlohmann::json fj = {{"index", indices[k] + 1},
                         {"timestamp", frame.timestamp},
                         {"status", ToString(r.status)},
                         {"reason", r.reason},
                         {"path", r.path},
                         {"matched", r.matched.size()},
                         {"segments", r.segments},
                         {"detection_coverage", r.detection_coverage},
                         {"visible_edges", r.visible_edges},
                         {"mean_error_px", r.mean_error_px},
                         {"m3", {{"candidates", r.m3_candidates}, {"triplets", r.m3_triplets},
                                 {"solutions", r.m3_solutions}, {"peak_votes", r.accumulator_peak}}},
                         {"m4_rounds", r.m4_rounds},
                         {"integrity", IntegrityJson(r)},
                         {"time_ms", {{"detect", r.times.detect_ms}, {"m3", r.times.m3_ms},
                                      {"m4", r.times.m4_ms}, {"integrity", r.times.integrity_ms},
                                      {"relocalize", r.times.relocalize_ms}, {"total", r.times.total_ms}}},
                         {"pose", {r.world_from_cam.translation.x(), r.world_from_cam.translation.y(),
                                   r.world_from_cam.translation.z(), r.world_from_cam.rotation.x(),
                                   r.world_from_cam.rotation.y(), r.world_from_cam.rotation.z(),
                                   r.world_from_cam.rotation.w()}},
                         {"attitude", {{"rx_deg", r.attitude.rx_deg}, {"ry_deg", r.attitude.ry_deg},
                                       {"rz_deg", r.attitude.rz_deg}, {"tx", r.attitude.tx},
                                       {"ty", r.attitude.ty}, {"tz", r.attitude.tz}}}};
    nlohmann::json edges = nlohmann::json::array();
    for (const MatchedEdge& m : r.matched) {
      edges.push_back({{"edge", m.edge_id}, {"points", {m.point_i, m.point_j}},
                       {"segment", {m.segment.p1.x(), m.segment.p1.y(), m.segment.p2.x(), m.segment.p2.y()}},
                       {"residual_px", m.residual_px}});
    }
    fj["matched_edges"] = edges;
    // A global search on this frame, or the candidates being told apart.
    if (r.relocalization) fj["relocalization"] = RelocalizeJson(*r.relocalization);
    if (te) {
      fj["t_err_m"] = *te;
      fj["r_err_deg"] = *re;
      fj["object_t_err_m"] = *oe;
      fj["success"] = ok_frame;
    }
    frames_json.push_back(fj);

    if (!o.overlays.empty()) {
      cv::Mat canvas = ToBgr(image, cv::Size(seq.camera.width, seq.camera.height));
      DrawModel(&canvas, seq.model, seq.camera, r.world_from_cam.Inverse());
      std::vector<Segment> matched;
      for (const MatchedEdge& m : r.matched) matched.push_back(m.segment);
      DrawIdealSegments(&canvas, seq.camera, matched);
      char head[160];
      std::snprintf(head, sizeof head, "frame %zu  %s  %zu matched  %.2f px  %s", indices[k] + 1,
                    ToString(r.status), r.matched.size(), r.mean_error_px, r.path.c_str());
      std::vector<std::string> text = {head, AttitudeText(r.attitude)};
      if (r.status == TrackStatus::kLost && r.has_last_trusted) {
        text.push_back(LastTrustedText(r.last_trusted_age_frames, r.last_trusted_age_s));
      }
      if (const std::string figures = IntegrityText(r.integrity); !figures.empty()) text.push_back(figures);
      if (!r.reason.empty()) text.push_back(r.reason);
      DrawTextLines(&canvas, text);
      char name[32];
      std::snprintf(name, sizeof name, "%05zu.png", indices[k] + 1);
      WritePng(canvas, std::filesystem::path(o.overlays) / name);
    }
  }
  if (tty) std::fprintf(stderr, "\r\033[K");

  // Summary.
  const int n = static_cast<int>(indices.size());
  std::printf("\nsummary: %d frames: %d OK, %d DEGRADED, %d LOST\n", n, counts[0], counts[1], counts[2]);
  if (scored > 0) {
    std::printf("success (t <= %.3g m, r <= %.3g deg): %d/%d (%.1f%%)\n", o.max_t, o.max_r, success,
                scored, 100.0 * success / scored);
    std::printf("camera position error:   mean %.2f mm, median %.2f mm, max %.2f mm\n",
                Mean(t_err) * 1000, Percentile(t_err, 0.5) * 1000, Max(t_err) * 1000);
    std::printf("rotation error:          mean %.3f deg, median %.3f deg, max %.3f deg\n",
                Mean(r_err), Percentile(r_err, 0.5), Max(r_err));
    std::printf("object-in-camera error:  mean %.2f mm, median %.2f mm, max %.2f mm\n",
                Mean(obj_err) * 1000, Percentile(obj_err, 0.5) * 1000, Max(obj_err) * 1000);
  }
  std::printf("time per frame (ms):     detect median %.2f p95 %.2f | m3 median %.2f p95 %.2f | "
              "m4 median %.2f p95 %.2f | total median %.2f p95 %.2f\n",
              Percentile(t_detect, 0.5), Percentile(t_detect, 0.95), Percentile(t_m3, 0.5),
              Percentile(t_m3, 0.95), Percentile(t_m4, 0.5), Percentile(t_m4, 0.95),
              Percentile(t_total, 0.5), Percentile(t_total, 0.95));

  if (!o.out.empty()) WriteTum(estimate, o.out);
  if (!o.report.empty()) {
    nlohmann::json summary = {{"frames", n},
                              {"ok", counts[0]},
                              {"degraded", counts[1]},
                              {"lost", counts[2]},
                              {"stride", o.stride},
                              {"time_ms", {{"detect_median", Percentile(t_detect, 0.5)},
                                           {"detect_p95", Percentile(t_detect, 0.95)},
                                           {"m3_median", Percentile(t_m3, 0.5)},
                                           {"m3_p95", Percentile(t_m3, 0.95)},
                                           {"m4_median", Percentile(t_m4, 0.5)},
                                           {"m4_p95", Percentile(t_m4, 0.95)},
                                           {"total_median", Percentile(t_total, 0.5)},
                                           {"total_p95", Percentile(t_total, 0.95)}}}};
    if (scored > 0) {
      summary["success"] = success;
      summary["scored"] = scored;
      summary["success_rate"] = static_cast<double>(success) / scored;
      summary["max_t_m"] = o.max_t;
      summary["max_r_deg"] = o.max_r;
      summary["t_err_m"] = {{"mean", Mean(t_err)}, {"median", Percentile(t_err, 0.5)}, {"max", Max(t_err)}};
      summary["r_err_deg"] = {{"mean", Mean(r_err)}, {"median", Percentile(r_err, 0.5)}, {"max", Max(r_err)}};
      summary["object_t_err_m"] = {{"mean", Mean(obj_err)}, {"median", Percentile(obj_err, 0.5)},
                                   {"max", Max(obj_err)}};
    }
    const nlohmann::json report = {{"sequence", o.sequence}, {"frames", frames_json}, {"summary", summary}};
    std::ofstream out(o.report);
    if (!out) throw Error(o.report + ": cannot write the report");
    out << report.dump(2) << "\n";
  }
  if (!o.plot.empty()) WritePng(PlotRunTopView(gt_track, odom_track, est_track, seq.up), o.plot);
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("track", "Track a sequence frame by frame (M3/M4), score it against ground truth");
  auto o = std::make_shared<TrackOptions>();
  sub->add_option("--sequence", o->sequence, "Sequence directory or sequence.yaml");
  sub->add_option("--config", o->config, "Tracker config YAML (see --print-config)");
  sub->add_option("--out", o->out, "TUM trajectory of the estimated world-from-camera poses");
  sub->add_option("--report", o->report, "JSON report: frames and summary");
  sub->add_option("--overlays", o->overlays, "Folder for one PNG per frame (model, matches, attitude)");
  sub->add_option("--plot", o->plot, "Top-view PNG of ground truth, odometry and estimate");
  sub->add_option("--stride", o->stride, "Use every K-th frame")->check(Positive());
  sub->add_flag("--no-odometry", o->no_odometry, "Ignore the odometry (constant-velocity prediction)");
  sub->add_option("--detector", o->detector, "Segment detector (chain, lsd, edlines, fld)");
  sub->add_option("--max-t", o->max_t, "Success threshold on the position error, metres")->check(Positive());
  sub->add_option("--max-r", o->max_r, "Success threshold on the rotation error, degrees")->check(Positive());
  sub->add_flag("--print-config", o->print_config, "Print the config in force as YAML and exit");
  sub->add_flag("--quiet", o->quiet, "No progress bar");
  sub->add_option("--init", o->init,
                  "First pose: auto (initial_pose if the manifest has one, else the "
                  "correspondences), pose, correspondences (M1 + M2), or global (found from the "
                  "images alone: no pose, no correspondences)");
  return Command{sub, [o] { return RunTrack(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
