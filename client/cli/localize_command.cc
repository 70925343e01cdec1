// `ulysse localize`: global localization of one frame of a sequence, from the
// image, the model and the camera alone (no ground truth, no odometry, no
// initial pose: for planar motion only the camera's height and tilt, from the
// manifest's robot_from_cam or else from initial_pose).
#include <cstdio>
#include <memory>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "client/cli/result_json.h"
#include "core/base/error.h"
#include "core/io/sequence.h"
#include "core/tracking/localizer.h"
#include "core/viz/overlay.h"

namespace ulysse::cli {
namespace {

struct LocalizeOptions {
  std::string sequence;
  int frame = 1;
  std::string config;
  bool json = false;
  std::string overlay;
};

int RunLocalize(const LocalizeOptions& o) {
  TrackerConfig config;
  if (!o.config.empty()) config = LoadTrackerConfig(o.config);
  const Sequence seq = LoadSequence(o.sequence);
  if (o.frame < 1 || o.frame > static_cast<int>(seq.frames.size())) {
    throw Error("--frame " + std::to_string(o.frame) + " is out of range 1.." + std::to_string(seq.frames.size()));
  }
  MotionSpec motion;
  motion.model = seq.motion;
  motion.up = seq.up;
  Localizer localizer(std::make_shared<const SiteModel>(seq.model), seq.camera, config, motion);
  if (auto why = localizer.Check()) throw Error(*why);
  if (const std::optional<CameraLevel> level = CameraLevelOfSequence(seq)) localizer.SetCameraLevel(*level);
  const cv::Mat image = ReadGray(seq.frames[o.frame - 1].path);
  const RelocalizeResult r = localizer.Relocalize(image);

  if (o.json) {
    std::printf("%s\n", RelocalizeJson(r).dump(2).c_str());
  } else {
    const Rigid3& p = r.world_from_cam;
    std::printf("frame %d: %s in %.0f ms (%d segments, %d vertical): %s\n", o.frame, ToString(r.status), r.time_ms,
                r.segments, r.vertical_segments, r.reason.c_str());
    std::printf("world_from_cam %s\n", FormatTum(seq.frames[o.frame - 1].timestamp, p).c_str());
    for (const StructureSymmetry& sym : localizer.symmetries()) {
      std::printf("  model symmetry: %s (%d edges, %.0f%%)\n", sym.Describe().c_str(), sym.support, 100 * sym.fraction);
    }
    for (size_t i = 0; i < r.hypotheses.size() && i < 5; ++i) {
      const PoseHypothesis& h = r.hypotheses[i];
      std::printf("  hypothesis %zu: score %.0f px, %d matches, %.2f px, at %.2f %.2f %.2f\n", i + 1, h.score,
                  h.matches, h.mean_error_px, h.world_from_cam.translation.x(), h.world_from_cam.translation.y(),
                  h.world_from_cam.translation.z());
    }
  }
  if (!o.overlay.empty()) {
    cv::Mat canvas = ToBgr(image);
    for (size_t i = r.hypotheses.size(); i-- > 1;) {
      if (i < 4) DrawModel(&canvas, seq.model, seq.camera, r.hypotheses[i].world_from_cam.Inverse(), colors::kSegment);
    }
    if (!r.hypotheses.empty()) DrawModel(&canvas, seq.model, seq.camera, r.world_from_cam.Inverse());
    char head[200];
    std::snprintf(head, sizeof head, "frame %d  global localization: %s  %.0f ms  %zu hypotheses", o.frame,
                  ToString(r.status), r.time_ms, r.hypotheses.size());
    DrawTextLines(&canvas, {head, r.reason.substr(0, 110)});
    WritePng(canvas, o.overlay);
  }
  return r.status == RelocalizeStatus::kFailed ? kExitFailed : kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("localize", "Global localization of one frame: no initial pose, no odometry");
  auto o = std::make_shared<LocalizeOptions>();
  sub->add_option("--sequence", o->sequence, "Sequence directory or sequence.yaml")->required();
  sub->add_option("--frame", o->frame, "Frame number, 1-based")->capture_default_str();
  sub->add_option("--config", o->config, "Tracker config YAML");
  sub->add_flag("--json", o->json,
                "Print one JSON object: status, reason, runner_up_ratio, symmetric_ratio, separation (the winner "
                "refitted without its doubtful matches), world_from_cam, time_ms, hypotheses");
  sub->add_option("--overlay", o->overlay, "PNG of the frame with the winner (orange) and runners-up (blue)");
  return Command{sub, [o] { return RunLocalize(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
