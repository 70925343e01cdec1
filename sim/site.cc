#include "sim/site.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/base/error.h"

namespace ulysse::sim {
namespace {

namespace fs = std::filesystem;

struct Reader {
  std::string file;

  Error At(const YAML::Node& node, const std::string& message) const {
    const int line = node.Mark().line >= 0 ? node.Mark().line + 1 : 1;
    return ErrorAt(file, line, message);
  }
  double Number(const YAML::Node& node, const std::string& what) const {
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) throw At(node, "'" + what + "' must be finite");
      return v;
    } catch (const YAML::Exception&) {
      throw At(node, "'" + what + "' must be a number");
    }
  }
  double Number(const YAML::Node& map, const std::string& key, double fallback) const {
    const YAML::Node n = map[key];
    return n.IsDefined() && !n.IsNull() ? Number(n, key) : fallback;
  }
  std::vector<double> Numbers(const YAML::Node& node, const std::string& what, int size) const {
    if (!node.IsSequence() || (size >= 0 && static_cast<int>(node.size()) != size)) {
      throw At(node, "'" + what + "' must be a list of " + (size >= 0 ? std::to_string(size) : "") + " numbers");
    }
    std::vector<double> out;
    for (const YAML::Node& v : node) out.push_back(Number(v, what));
    return out;
  }
  Vector3 Vec3(const YAML::Node& node, const std::string& what) const {
    const std::vector<double> v = Numbers(node, what, 3);
    return Vector3(v[0], v[1], v[2]);
  }
  YAML::Node Require(const YAML::Node& map, const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined() || n.IsNull()) throw At(map, "missing key '" + key + "'");
    return n;
  }
};

}  // namespace

Site LoadSite(const fs::path& directory_or_yaml) {
  std::error_code ec;
  fs::path yaml = directory_or_yaml;
  if (fs::is_directory(yaml, ec)) yaml /= "site.yaml";
  if (!fs::is_regular_file(yaml, ec)) throw Error(yaml.string() + ": no such site file (site.yaml)");
  const Reader r{yaml.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml.string());
  } catch (const YAML::ParserException& e) {
    throw ErrorAt(r.file, e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw r.At(root, "expected a site description (a YAML map)");

  Site site;
  site.directory = fs::absolute(yaml.parent_path()).lexically_normal();
  site.name = root["name"].IsDefined() ? root["name"].as<std::string>() : site.directory.filename().string();
  auto path_of = [&](const std::string& key, const std::string& fallback) {
    const YAML::Node n = root[key];
    const fs::path p = site.directory / (n.IsDefined() ? n.as<std::string>() : fallback);
    if (!fs::is_regular_file(p, ec)) throw r.At(n.IsDefined() ? n : root, "no such file " + p.string());
    return p;
  };
  site.model_path = path_of("model", "model.cao");
  site.scene_path = path_of("scene", "scene.cao");

  const YAML::Node cam = r.Require(root, "camera");
  site.camera.width = static_cast<int>(r.Number(r.Require(cam, "width"), "width"));
  site.camera.height = static_cast<int>(r.Number(r.Require(cam, "height"), "height"));
  site.camera.fx = r.Number(r.Require(cam, "fx"), "fx");
  site.camera.fy = r.Number(r.Require(cam, "fy"), "fy");
  site.camera.cx = r.Number(r.Require(cam, "cx"), "cx");
  site.camera.cy = r.Number(r.Require(cam, "cy"), "cy");
  if (cam["distortion"].IsDefined()) {
    const std::vector<double> d = r.Numbers(cam["distortion"], "distortion", 5);
    std::copy(d.begin(), d.end(), site.camera.distortion.begin());
  }
  if (auto why = site.camera.Validate()) throw r.At(cam, "bad camera: " + *why);

  if (const YAML::Node mount = root["mount"]; mount.IsDefined()) {
    site.mount.height_m = r.Number(mount, "height", site.mount.height_m);
    site.mount.tilt_deg = r.Number(mount, "tilt_deg", site.mount.tilt_deg);
  }

  const YAML::Node path = r.Require(root, "path");
  site.step_m = r.Number(path, "step", site.step_m);
  site.frame_period_s = r.Number(path, "frame_period", site.frame_period_s);
  if (!(site.step_m > 0)) throw r.At(path, "'step' must be > 0");
  if (!(site.frame_period_s > 0)) throw r.At(path, "'frame_period' must be > 0");
  const YAML::Node waypoints = r.Require(path, "waypoints");
  if (!waypoints.IsSequence() || waypoints.size() < 2) {
    throw r.At(waypoints, "'waypoints' must list at least 2 [x, z, heading_deg]");
  }
  for (const YAML::Node& w : waypoints) {
    const std::vector<double> v = r.Numbers(w, "waypoint [x, z, heading_deg]", 3);
    site.waypoints.push_back(FloorPose{v[0], v[1], v[2]});
  }

  if (const YAML::Node light = root["lighting"]; light.IsDefined()) {
    RenderOptions& o = site.render;
    if (light["direction"].IsDefined()) o.light_direction = r.Vec3(light["direction"], "direction");
    o.ambient = r.Number(light, "ambient", o.ambient);
    o.diffuse = r.Number(light, "diffuse", o.diffuse);
    o.background = r.Number(light, "background", o.background);
    o.floor_tile_m = r.Number(light, "floor_tile", o.floor_tile_m);
    o.texture_amplitude = r.Number(light, "texture", o.texture_amplitude);
    if (light["albedo"].IsDefined()) {
      const std::vector<double> a = r.Numbers(light["albedo"], "albedo [min, max]", 2);
      o.albedo_min = a[0];
      o.albedo_max = a[1];
    }
  }

  if (const YAML::Node clutter = root["clutter"]; clutter.IsDefined()) {
    if (!clutter.IsSequence()) throw r.At(clutter, "'clutter' must be a list of regions");
    for (const YAML::Node& c : clutter) {
      ClutterRegion region;
      region.min = r.Vec3(r.Require(c, "min"), "min");
      region.max = r.Vec3(r.Require(c, "max"), "max");
      if ((region.max - region.min).minCoeff() < 0) throw r.At(c, "clutter region: 'max' must be >= 'min'");
      region.count = r.Number(c, "count", region.count);
      if (c["size"].IsDefined()) {
        const std::vector<double> s = r.Numbers(c["size"], "size [min, max]", 2);
        region.min_size = s[0];
        region.max_size = s[1];
      }
      if (c["on_floor"].IsDefined()) region.on_floor = c["on_floor"].as<bool>();
      region.max_yaw_deg = r.Number(c, "max_yaw_deg", region.max_yaw_deg);
      site.clutter.push_back(region);
    }
  }
  return site;
}

fs::path FindSite(const std::string& name_or_dir, const std::vector<fs::path>& roots) {
  std::error_code ec;
  if (fs::is_regular_file(fs::path(name_or_dir) / "site.yaml", ec)) return fs::absolute(name_or_dir);
  std::ostringstream looked;
  for (const fs::path& root : roots) {
    const fs::path candidate = root / name_or_dir;
    if (fs::is_regular_file(candidate / "site.yaml", ec)) return fs::absolute(candidate).lexically_normal();
    looked << " " << candidate.string();
  }
  throw Error("no site '" + name_or_dir + "' (no site.yaml in it nor in" + looked.str() + ")");
}

}  // namespace ulysse::sim
