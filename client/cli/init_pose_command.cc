// `ulysse init-pose`: the paper's first step on the first frame of a sequence:
// every M1 candidate from the correspondences, the chosen one, and its M2
// refinement, in attitude parameters and TUM form.
#include <cstdio>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#include "client/cli/cli_util.h"
#include "client/cli/result_json.h"
#include "client/cli/commands.h"
#include "core/base/error.h"
#include "core/estimators/correspondence_matches.h"
#include "core/estimators/initial_pose.h"
#include "core/io/sequence.h"
#include "core/viz/overlay.h"

namespace ulysse::cli {
namespace {

struct InitPoseOptions {
  std::string sequence;
  std::string correspondences;
  bool json = false;
  std::string out;
  std::string overlay;
};

int RunInitPose(const InitPoseOptions& o) {
  const Sequence seq = LoadSequence(o.sequence);
  const std::vector<Correspondence> correspondences =
      o.correspondences.empty() ? seq.initial_correspondences : ReadCorrespondences(o.correspondences);
  if (correspondences.size() < 3) {
    throw Error("need at least 3 correspondences, got " + std::to_string(correspondences.size()) +
                (o.correspondences.empty() ? " in the sequence's initial_correspondences"
                                           : " in " + o.correspondences));
  }
  const std::vector<LineMatch> matches =
      MatchesFromCorrespondences(seq.model, seq.camera, correspondences);
  const InitialPoseResult result = EstimateInitialPose(matches, seq.camera);
  const double t0 = seq.frames.empty() ? 0.0 : seq.frames.front().timestamp;

  // Ground truth of the first frame, when there is one, to score the result.
  const StampedPose* gt = FindNearestPose(seq.groundtruth, t0, 1e-6);

  nlohmann::json j;
  j["correspondences"] = correspondences.size();
  j["ok"] = result.ok;
  j["message"] = result.message;
  j["candidates"] = nlohmann::json::array();
  for (size_t i = 0; i < result.candidates.size(); ++i) {
    const InitialPoseCandidate& c = result.candidates[i];
    j["candidates"].push_back({{"index", i},
                               {"triplet", c.triplet},
                               {"mean_error_px", c.mean_error_px},
                               {"attitude", AttitudeJson(AttitudeFromCamFromWorld(c.cam_from_world))}});
  }
  j["chosen"] = result.chosen;
  Rigid3 world_from_cam;
  if (result.ok) {
    const LinePoseSummary& r = result.refined;
    world_from_cam = r.cam_from_world.Inverse();
    j["refined"] = {{"attitude", AttitudeJson(AttitudeFromCamFromWorld(r.cam_from_world))},
                    {"world_from_cam_tum", TumJson(world_from_cam)},
                    {"mean_error_px", r.mean_error_px},
                    {"iterations", r.iterations},
                    {"converged", r.converged},
                    {"residuals_px", r.residuals_px}};
    if (gt) {
      j["groundtruth_error"] = {{"position_m", PositionDistance(world_from_cam, gt->pose)},
                                {"rotation_deg", RotationDistanceDeg(world_from_cam, gt->pose)}};
    }
  }

  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%zu correspondences, %zu M1 candidates after the filters\n", correspondences.size(),
                result.candidates.size());
    std::printf("  %-4s %-12s %-10s %s\n", "#", "triplet", "error px", "attitude");
    for (size_t i = 0; i < result.candidates.size(); ++i) {
      const InitialPoseCandidate& c = result.candidates[i];
      std::printf("%s %-4zu %-12s %-10.3f %s\n", int(i) == result.chosen ? "*" : " ", i,
                  (std::to_string(c.triplet[0]) + "," + std::to_string(c.triplet[1]) + "," +
                   std::to_string(c.triplet[2]))
                      .c_str(),
                  c.mean_error_px, AttitudeText(AttitudeFromCamFromWorld(c.cam_from_world)).c_str());
    }
    if (!result.ok) {
      std::printf("no initial pose: %s\n", result.message.c_str());
    } else {
      const LinePoseSummary& r = result.refined;
      std::printf("M2 refinement: mean error %.3f px, %d iterations, %s\n", r.mean_error_px,
                  r.iterations, r.converged ? "converged" : "not converged");
      std::printf("  attitude  %s\n", AttitudeText(AttitudeFromCamFromWorld(r.cam_from_world)).c_str());
      std::printf("  TUM       %s\n", FormatTum(t0, world_from_cam).c_str());
      if (gt) {
        std::printf("  vs ground truth: position %.2f mm, rotation %.3f deg\n",
                    1000 * PositionDistance(world_from_cam, gt->pose),
                    RotationDistanceDeg(world_from_cam, gt->pose));
      }
    }
  }
  if (!result.ok) return kExitFailed;

  if (!o.out.empty()) {
    std::ofstream f(o.out);
    if (!f) throw Error(o.out + ": cannot write");
    f << FormatTum(t0, world_from_cam) << "\n";
  }
  if (!o.overlay.empty()) {
    cv::Mat canvas = ToBgr(ReadGray(seq.frames.front().path));
    DrawModel(&canvas, seq.model, seq.camera, result.refined.cam_from_world);
    std::vector<Segment> segs;
    for (const LineMatch& m : matches) {
      Segment s;
      s.p1 = m.s1;
      s.p2 = m.s2;
      segs.push_back(s);
    }
    DrawIdealSegments(&canvas, seq.camera, segs);
    char err[64];
    std::snprintf(err, sizeof err, "initial pose: M2 mean error %.3f px", result.refined.mean_error_px);
    DrawTextLines(&canvas, {err, AttitudeText(AttitudeFromCamFromWorld(result.refined.cam_from_world))});
    WritePng(canvas, o.overlay);
  }
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto o = std::make_shared<InitPoseOptions>();
  CLI::App* sub = app.add_subcommand(
      "init-pose", "Initial pose of the first frame from >= 3 edge/segment correspondences (M1 + M2)");
  sub->add_option("--sequence", o->sequence, "sequence directory or manifest")->required();
  sub->add_option("--correspondences", o->correspondences,
                  "init.yaml to use instead of the sequence's initial_correspondences");
  sub->add_flag("--json", o->json, "print the result as JSON");
  sub->add_option("--out", o->out, "write the refined world-from-camera pose as one TUM line");
  sub->add_option("--overlay", o->overlay, "write the first frame with the model at the pose (PNG)");
  return Command{sub, [o] { return RunInitPose(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
