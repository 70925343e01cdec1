// LoadSequence: sequence.yaml and the files it names (docs/formats.md).
#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/error.h"
#include "core/io/correspondence_io.h"
#include "core/io/sequence.h"
#include "core/io/yaml_util.h"
#include "core/scene/model_loader.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;

const std::set<std::string>& KnownKeys() {
  static const std::set<std::string> keys = {
      "camera", "model", "frames", "groundtruth", "odometry",
      "motion", "up", "initial_pose", "initial_correspondences", "robot_from_cam"};
  return keys;
}

// A path value of the manifest, resolved against its directory; the file must exist.
fs::path ReadPath(const std::string& file, const fs::path& directory, const YAML::Node& node,
                  const std::string& key) {
  const std::string value = io::ReadString(file, node, key);
  if (value.empty()) throw io::ErrorAtNode(file, node, "'" + key + "' must name a file");
  const fs::path resolved = (directory / fs::path(value)).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec)) {
    throw io::ErrorAtNode(file, node, "no such file " + value + " (" + key + ")");
  }
  return resolved;
}

// [tx, ty, tz, qx, qy, qz, qw], the TUM order.
Rigid3 ReadPose(const std::string& file, const YAML::Node& node, const std::string& key) {
  const std::vector<double> v = io::ReadFiniteDoubles(file, node, key + " [tx, ty, tz, qx, qy, qz, qw]", 7);
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (q.norm() < 1e-9) throw io::ErrorAtNode(file, node, "'" + key + "' quaternion has zero norm");
  return Rigid3(q.normalized(), Vector3(v[0], v[1], v[2]));
}

// Frames without a ground-truth pose within 1 ms, said once.
void CheckCoverage(const Sequence& s, const std::string& file, int line, std::vector<std::string>& warnings) {
  std::vector<double> stamps;
  for (const StampedPose& p : s.groundtruth) stamps.push_back(p.timestamp);
  std::sort(stamps.begin(), stamps.end());
  int missing = 0;
  for (const FrameRef& f : s.frames) {
    const auto it = std::lower_bound(stamps.begin(), stamps.end(), f.timestamp - 1e-3);
    if (it == stamps.end() || *it > f.timestamp + 1e-3) ++missing;
  }
  if (missing > 0) {
    warnings.push_back(file + ":" + std::to_string(line) + ": " + std::to_string(missing) +
                       " of " + std::to_string(s.frames.size()) +
                       " frames have no ground-truth pose within 1 ms");
  }
}

}  // namespace

Sequence LoadSequence(const fs::path& directory_or_manifest) {
  std::error_code ec;
  fs::path manifest = directory_or_manifest;
  if (fs::is_directory(manifest, ec)) manifest /= "sequence.yaml";
  if (!fs::is_regular_file(manifest, ec)) {
    throw Error(manifest.string() +
                ": no such sequence (expected a directory with sequence.yaml, or a manifest)");
  }
  manifest = fs::absolute(manifest).lexically_normal();
  const std::string file = manifest.string();
  const YAML::Node root = io::LoadYamlFile(manifest);
  if (!root.IsMap()) throw io::ErrorAtNode(file, root, "expected a sequence manifest (a YAML map)");

  Sequence s;
  s.directory = manifest.parent_path();
  for (const auto& item : root) {
    const std::string key = item.first.IsScalar() ? item.first.Scalar() : std::string("?");
    if (!KnownKeys().count(key)) {
      s.warnings.push_back(file + ":" + std::to_string(io::LineOf(item.first)) +
                           ": unknown key '" + key + "' ignored");
    }
  }

  s.camera = LoadCamera(ReadPath(file, s.directory, io::Require(file, root, "camera"), "camera"));
  s.model_path = ReadPath(file, s.directory, io::Require(file, root, "model"), "model");
  s.model = LoadSiteModel(s.model_path);
  const YAML::Node frames_node = io::Require(file, root, "frames");
  s.frames = ReadFrameList(ReadPath(file, s.directory, frames_node, "frames"), s.directory);
  if (s.frames.empty()) throw io::ErrorAtNode(file, frames_node, "the frame list has no frames");

  if (const YAML::Node n = root["groundtruth"]; n.IsDefined() && !n.IsNull()) {
    s.groundtruth = ReadTum(ReadPath(file, s.directory, n, "groundtruth"));
    CheckCoverage(s, file, io::LineOf(n), s.warnings);
  }
  if (const YAML::Node n = root["odometry"]; n.IsDefined() && !n.IsNull()) {
    s.odometry = ReadTum(ReadPath(file, s.directory, n, "odometry"));
  }

  if (const YAML::Node n = root["motion"]; n.IsDefined() && !n.IsNull()) {
    const std::string motion = io::ReadString(file, n, "motion");
    if (motion == "planar") {
      s.motion = MotionModel::kPlanar;
    } else if (motion == "free") {
      s.motion = MotionModel::kFree;
    } else {
      throw io::ErrorAtNode(file, n, "'motion' must be planar or free, got '" + motion + "'");
    }
  }
  if (const YAML::Node n = root["up"]; n.IsDefined() && !n.IsNull()) {
    const std::vector<double> v = io::ReadFiniteDoubles(file, n, "up", 3);
    const Vector3 up(v[0], v[1], v[2]);
    if (up.norm() < 1e-9) throw io::ErrorAtNode(file, n, "'up' must be a non-zero vector");
    s.up = up.normalized();
  }

  const YAML::Node pose = root["initial_pose"];
  const YAML::Node init = root["initial_correspondences"];
  const bool has_pose = pose.IsDefined() && !pose.IsNull();
  const bool has_init = init.IsDefined() && !init.IsNull();
  // Neither is needed: global localization finds the first pose alone.
  if (const YAML::Node n = root["robot_from_cam"]; n.IsDefined() && !n.IsNull()) {
    s.robot_from_cam = ReadPose(file, n, "robot_from_cam");
  }
  if (has_pose) s.initial_world_from_cam = ReadPose(file, pose, "initial_pose");
  if (has_init) {
    const fs::path init_path = ReadPath(file, s.directory, init, "initial_correspondences");
    const std::string init_file = init_path.string();
    for (const CorrespondenceLine& c : ReadCorrespondenceLines(init_path)) {
      const Correspondence& k = c.correspondence;
      // Built by appends: GCC 12 warns falsely (-Wrestrict) on "[" + std::string&&.
      std::string pair("[");
      pair.append(std::to_string(k.point_i)).append(", ").append(std::to_string(k.point_j)).append("]");
      const int n_points = static_cast<int>(s.model.vertices.size());
      if (k.point_i >= n_points || k.point_j >= n_points) {
        throw ErrorAt(init_file, c.line,
                      "edge " + pair + ": the model has " + std::to_string(n_points) + " points");
      }
      if (!s.model.EdgeByPoints(k.point_i, k.point_j)) {
        throw ErrorAt(init_file, c.line, "edge " + pair + " is not an edge of the model " +
                                             s.model_path.filename().string());
      }
      s.initial_correspondences.push_back(k);
    }
  }
  return s;
}

}  // namespace ulysse
