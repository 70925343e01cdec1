#pragma once
// Synthetic runs: a robot driving a site's path, rendered frames, ground truth,
// odometry that underestimates the motion (scaled by a factor, as the paper's
// odometry did) plus noise, and the first frame's manual correspondences,
// written in the sequence format (core/io/sequence.h, docs/formats.md).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/io/sequence.h"
#include "sim/border_stripes.h"
#include "sim/site.h"

namespace ulysse::sim {

// A robot carried elsewhere unseen: after frame `after_frame` (1-based) it is
// at path position `to_position` (1-based: the pose frame `to_position` would
// have had), and drives on from there, while the odometry carries on as if
// nothing happened.
struct Kidnap {
  int after_frame = 0;
  int to_position = 0;
};

struct RunOptions {
  int frames = 30;                  // poses on the path (the paper's experiment had 5)
  double step_m = 0;                // metres per frame; 0 = the site's
  double odometry_scale = 0.75;     // odometry relative motion = scale * true (translation and yaw)
  std::optional<double> odometry_yaw_scale;  // the yaw's own scale (unset: odometry_scale)
  double odometry_noise_m = 0.005;  // per step, std-dev on each floor axis
  double odometry_noise_deg = 0.1;  // per step, std-dev of the yaw
  double drop_fraction = 0;         // of frames after the first left out of frames.txt
  double clutter_density = 1.0;     // scales the site's clutter regions (0 = none)
  BorderStripes stripes;            // paint inside the model faces' borders (inset 0 = none)
  std::uint64_t seed = 1;           // everything random in the run
  // Overrides of the site's defaults (unset = the site's / RenderOptions').
  std::optional<double> noise_sigma;     // gray levels
  std::optional<double> blur_sigma_px;
  std::optional<double> light_factor;
  std::optional<double> camera_height_m;
  std::optional<double> tilt_deg;
  std::optional<std::array<double, 5>> distortion;
  int initial_correspondences = 8;  // wanted in init.yaml
  double initial_noise_px = 0.5;
  bool write_initial_pose = true;   // also write initial_pose (the true first pose)
  std::vector<Kidnap> kidnaps;      // in increasing after_frame
};

struct RunSummary {
  std::filesystem::path directory;
  int frames = 0;          // poses generated (odometry has them all)
  int frames_written = 0;  // images in frames.txt (and ground-truth poses)
  int frames_dropped = 0;
  int model_vertices = 0, model_edges = 0, model_faces = 0;
  int scene_faces = 0;     // rendered, clutter included
  int clutter_boxes = 0;
  int stripes = 0;         // painted quads (BorderStripes)
  int initial_correspondences = 0;
  double visible_edges_mean = 0;  // model edges with a visible piece, per written frame
  int visible_edges_min = 0, visible_edges_max = 0;
  double render_ms_mean = 0;      // per written frame, rendering only
  std::string Brief() const;
};

// Writes the run into `out_dir` (created; existing files of the same names
// are replaced): sequence.yaml, camera.yaml, model.cao (flattened),
// frames/NNNN.png (N = pose index + 1, so a dropped frame leaves a gap),
// frames.txt, groundtruth.txt (written frames), odometry.txt (every pose, in
// the odometry's own frame), init.yaml, simulation.yaml (the options used).
// Throws ulysse::Error on bad options or unwritable output.
RunSummary GenerateRun(const Site& site, const RunOptions& options, const std::filesystem::path& out_dir);

// The odometry of a true base trajectory: relative motions scaled and noised,
// integrated from `odom_from_base0`. Exposed for tests.
std::vector<Rigid3> SimulateOdometry(const std::vector<FloorPose>& truth, double scale, double yaw_scale,
                                     double noise_m, double noise_deg, const Rigid3& odom_from_base0,
                                     std::uint64_t seed);

// The poses the robot's own driving visits, frame by frame: the positions
// under the kidnaps, except that a carry is replaced by the step the robot
// would have driven (the odometry does not see it). Exposed for tests.
std::vector<FloorPose> DrivenPath(const std::vector<FloorPose>& positions, const std::vector<int>& position);

// Path position (0-based index into the sampled path) of each of `frames`
// frames under the kidnaps; identity without them. Throws ulysse::Error on
// kidnaps out of order or out of range.
std::vector<int> KidnappedPositions(int frames, const std::vector<Kidnap>& kidnaps);

}  // namespace ulysse::sim
