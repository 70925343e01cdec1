// `ulysse project`: the model drawn at a pose over a frame of a sequence; can
// also write the visible edges at that pose as init.yaml correspondences
// (projections with optional pixel noise), for tests and experiments.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "core/base/error.h"
#include "core/io/sequence.h"
#include "core/scene/edge_selection.h"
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
  for (const StampedPose& gt : seq.groundtruth) {
    if (std::abs(gt.timestamp - t) < 1e-6) {
      *source = "ground truth";
      return gt.pose;
    }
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
    // The longest piece of each edge; then long, spread edges of several directions.
    std::vector<VisibleEdge> longest;
    for (const VisibleEdge& v : visible) {
      auto it = std::find_if(longest.begin(), longest.end(),
                             [&](const VisibleEdge& p) { return p.edge_id == v.edge_id; });
      if (it == longest.end()) {
        longest.push_back(v);
      } else if ((v.p2 - v.p1).norm() > (it->p2 - it->p1).norm()) {
        *it = v;
      }
    }
    std::vector<EdgeCandidate> candidates;
    for (const VisibleEdge& v : longest) {
      const ModelEdge& e = seq.model.edges[v.edge_id];
      candidates.push_back(
          {v.edge_id, v.p1, v.p2, (seq.model.vertices[e.v2] - seq.model.vertices[e.v1]).normalized()});
    }
    EdgeSelectionOptions selection;
    selection.count = o.max_edges > 0 ? o.max_edges : int(candidates.size());
    std::vector<VisibleEdge> pieces;
    for (int k : SelectSpreadEdges(candidates, std::hypot(seq.camera.width, seq.camera.height), selection)) {
      pieces.push_back(longest[k]);
    }
    std::mt19937 rng(o.seed);
    std::normal_distribution<double> noise(0.0, o.noise_px);
    std::vector<Correspondence> out;
    for (const VisibleEdge& v : pieces) {
      const ModelEdge& e = seq.model.edges[v.edge_id];
      // Orient the segment like the edge (v1 -> v2) so the file reads naturally.
      Vector2 a = v.p1, b = v.p2;
      if ((cam_from_world * seq.model.vertices[e.v1] - cam_from_world * v.P1).norm() >
          (cam_from_world * seq.model.vertices[e.v1] - cam_from_world * v.P2).norm()) {
        std::swap(a, b);
      }
      Correspondence c;
      c.point_i = e.v1;
      c.point_j = e.v2;
      c.s1 = seq.camera.Distort(a) + (o.noise_px > 0 ? Vector2(noise(rng), noise(rng)) : Vector2::Zero());
      c.s2 = seq.camera.Distort(b) + (o.noise_px > 0 ? Vector2(noise(rng), noise(rng)) : Vector2::Zero());
      out.push_back(c);
    }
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
