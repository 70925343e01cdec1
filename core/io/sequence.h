#pragma once
// The sequence format (docs/formats.md): a directory with sequence.yaml naming
// the camera, the model, the frames, optional ground truth and odometry, the
// motion model and the first pose (or correspondences to compute it).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/camera.h"
#include "core/scene/site_model.h"

namespace ulysse {

struct StampedPose {
  double timestamp = 0;
  Rigid3 pose;  // as the file says: world_from_cam for ground truth and trajectories
};

struct FrameRef {
  double timestamp = 0;
  std::filesystem::path path;  // absolute (resolved against the manifest)
};

// One manual correspondence of the first frame: a model edge named by its two
// .cao point indices, and the segment in pixels of the (distorted) image.
struct Correspondence {
  int point_i = 0, point_j = 0;
  Vector2 s1 = Vector2::Zero(), s2 = Vector2::Zero();
};

enum class MotionModel { kPlanar, kFree };

struct Sequence {
  std::filesystem::path directory;
  Camera camera;
  std::filesystem::path model_path;
  SiteModel model;
  std::vector<FrameRef> frames;
  std::vector<StampedPose> groundtruth;  // empty when absent
  std::vector<StampedPose> odometry;     // empty when absent
  MotionModel motion = MotionModel::kPlanar;
  Vector3 up = Vector3::UnitY();
  std::optional<Rigid3> initial_world_from_cam;
  // The camera's mount: its pose in the robot's base frame (origin on the
  // floor, +y up, the base's heading 0 along -z). Planar global localization
  // takes the camera's height and tilt from it.
  std::optional<Rigid3> robot_from_cam;
  std::vector<Correspondence> initial_correspondences;
  std::vector<std::string> warnings;  // "file:line: ..." for what was read but ignored
};

// Each throws ulysse::Error ("file:line: what was expected") on bad input.
Sequence LoadSequence(const std::filesystem::path& directory_or_manifest);
Camera LoadCamera(const std::filesystem::path& path);  // OpenCV YAML or ROS camera_info
void SaveCamera(const Camera& camera, const std::filesystem::path& path);  // OpenCV YAML
std::vector<StampedPose> ReadTum(const std::filesystem::path& path);
// The pose of `poses` whose timestamp is nearest `timestamp`, if within
// `tolerance_s` (a frame's ground truth or odometry); nullptr otherwise.
const StampedPose* FindNearestPose(const std::vector<StampedPose>& poses, double timestamp,
                                   double tolerance_s = 1e-3);
void WriteTum(const std::vector<StampedPose>& poses, const std::filesystem::path& path);
// Paths in the list are relative to `base_directory` (empty: the list's own
// directory); every image must exist.
std::vector<FrameRef> ReadFrameList(const std::filesystem::path& path,
                                    const std::filesystem::path& base_directory = {});
std::vector<Correspondence> ReadCorrespondences(const std::filesystem::path& path);
void WriteCorrespondences(const std::vector<Correspondence>& correspondences,
                          const std::filesystem::path& path);

}  // namespace ulysse
