#pragma once
// A built-in site for synthetic runs: data/sites/<name>/site.yaml with the
// camera, the robot's mount and path, lighting and clutter, next to model.cao
// (the partial CAD model given to the tracker) and scene.cao (everything that
// is rendered: the model plus what it lacks). Format: data/sites/README.md.
#include <filesystem>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "sim/clutter.h"
#include "sim/planar_path.h"
#include "sim/renderer.h"

namespace ulysse::sim {

struct Site {
  std::string name;
  std::filesystem::path directory;
  std::filesystem::path model_path;  // model.cao unless site.yaml says otherwise
  std::filesystem::path scene_path;  // scene.cao unless site.yaml says otherwise
  Camera camera;
  CameraMount mount;
  std::vector<FloorPose> waypoints;
  double step_m = 0.15;          // metres travelled per frame
  double frame_period_s = 0.5;   // seconds between frames
  RenderOptions render;          // lighting and albedo from site.yaml, the rest default
  std::vector<ClutterRegion> clutter;
};

// Reads `directory`/site.yaml (or the .yaml file given). Throws ulysse::Error
// "file:line: what was expected".
Site LoadSite(const std::filesystem::path& directory_or_yaml);

// A site directory: `name_or_dir` itself when it is a directory holding
// site.yaml, else the first root/<name_or_dir> that holds one. Throws
// ulysse::Error listing where it looked.
std::filesystem::path FindSite(const std::string& name_or_dir,
                               const std::vector<std::filesystem::path>& roots);

}  // namespace ulysse::sim
