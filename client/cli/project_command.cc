// `ulysse project`: the model drawn at a pose over a frame of a sequence; can
// also write the visible edges at that pose as init.yaml correspondences
// (projections with optional pixel noise), for tests and experiments.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "core/base/error.h"
#include "core/io/sequence.h"
#include "core/estimators/correspondence_matches.h"
#include "core/scene/visibility.h"
#include "core/viz/overlay.h"

namespace ulysse::cli {
namespace {

struct ProjectOptions {
  std::string sequence;
  int frame = 1;
  std::string pose;
  std::string out;
  std::string correspondences_out;
  double noise_px = 0;
  int max_edges = 0;
  unsigned seed = 1;
};

// The pose to draw: --pose, else the frame's ground truth, else the initial pose.
Rigid3 ChoosePose(const Sequence& seq, const ProjectOptions& o, std::string* source) {
  if (!o.pose.empty()) {
    *source = "--pose";
    return ParsePose(o.pose, "--pose");
  }
  const double t = seq.frames[o.frame - 1].timestamp;
  if (const StampedPose* gt = FindNearestPose(seq.groundtruth, t, 1e-6)) {
    *source = "ground truth";
    return gt->pose;
  }
  if (o.frame == 1 && seq.initial_world_from_cam) {
    *source = "initial_pose";
    return *seq.initial_world_from_cam;
  }
  throw Error("frame " + std::to_string(o.frame) +
              " has no ground truth and no --pose was given (nor an initial_pose for frame 1)");
}

int RunProject(const ProjectOptions& o) {
  if (o.out.empty() && o.correspondences_out.empty()) {
    throw Error("nothing to do: give --out and/or --correspondences-out");
  }
  const Sequence seq = LoadSequence(o.sequence);
  if (o.frame < 1 || o.frame > int(seq.frames.size())) {
    throw Error("--frame " + std::to_string(o.frame) + " is out of range 1.." +
                std::to_string(seq.frames.size()));
  }
  std::string source;
  const Rigid3 world_from_cam = ChoosePose(seq, o, &source);
  const Rigid3 cam_from_world = world_from_cam.Inverse();
  const std::vector<VisibleEdge> visible = VisibleEdges(seq.model, seq.camera, cam_from_world);
  std::printf("frame %d, pose from %s: %zu visible edge pieces\n", o.frame, source.c_str(),
              visible.size());

  if (!o.out.empty()) {
    cv::Mat canvas = ToBgr(ReadGray(seq.frames[o.frame - 1].path));
    DrawModel(&canvas, seq.model, seq.camera, cam_from_world);
    DrawTextLines(&canvas, {"frame " + std::to_string(o.frame) + " (" + source + ")",
                            AttitudeText(AttitudeFromCamFromWorld(cam_from_world))});
    WritePng(canvas, o.out);
    std::printf("wrote %s\n", o.out.c_str());
  }
  if (!o.correspondences_out.empty()) {
    const std::vector<Correspondence> out = CorrespondencesAtPose(
        seq.model, seq.camera, cam_from_world, o.max_edges, o.noise_px, o.seed);
    WriteCorrespondences(out, o.correspondences_out);
    std::printf("wrote %zu correspondences (noise %.2f px) to %s\n", out.size(), o.noise_px,
                o.correspondences_out.c_str());
  }
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto o = std::make_shared<ProjectOptions>();
  CLI::App* sub = app.add_subcommand("project", "Draw the model at a pose over a frame");
  sub->add_option("--sequence", o->sequence, "sequence directory or manifest")->required();
  sub->add_option("--frame", o->frame, "frame number, 1-based (default 1)");
  sub->add_option("--pose", o->pose,
                  "world-from-camera tx,ty,tz,qx,qy,qz,qw (default: the frame's ground truth, "
                  "or the initial pose)");
  sub->add_option("--out", o->out, "overlay PNG to write");
  sub->add_option("--correspondences-out", o->correspondences_out,
                  "write the visible edges at the pose as init.yaml correspondences");
  sub->add_option("--noise", o->noise_px, "pixel noise (sigma) on written correspondences")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--max-edges", o->max_edges,
                  "keep N long, spread edges of several directions (0: all)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", o->seed, "random seed of the noise");
  return Command{sub, [o] { return RunProject(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
