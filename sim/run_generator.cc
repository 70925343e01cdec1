#include "sim/run_generator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/base/error.h"
#include "core/scene/model_loader.h"
#include "core/scene/visibility.h"
#include "sim/cao_writer.h"
#include "sim/initial_correspondences.h"

namespace ulysse::sim {
namespace {

namespace fs = std::filesystem;

std::string Num(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

std::string PoseList(const Rigid3& p) {
  const Eigen::Quaterniond& q = p.rotation;
  std::ostringstream s;
  s << std::setprecision(12) << "[" << p.translation.x() << ", " << p.translation.y() << ", "
    << p.translation.z() << ", " << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]";
  return s.str();
}

void Check(bool ok, const std::string& message) {
  if (!ok) throw Error("simulate: " + message);
}

}  // namespace

std::string RunSummary::Brief() const {
  std::ostringstream s;
  s << frames_written << " frames written (" << frames_dropped << " dropped of " << frames << "), model "
    << model_edges << " edges / " << model_faces << " faces, scene " << scene_faces << " faces ("
    << clutter_boxes << " clutter boxes, " << stripes << " painted stripes), visible model edges per frame " << std::fixed << std::setprecision(1)
    << visible_edges_mean << " [" << visible_edges_min << ", " << visible_edges_max << "], "
    << initial_correspondences << " initial correspondences, render " << std::setprecision(1) << render_ms_mean
    << " ms/frame";
  return s.str();
}

std::vector<int> KidnappedPositions(int frames, const std::vector<Kidnap>& kidnaps) {
  std::vector<int> position(std::max(0, frames));
  for (int k = 0; k < frames; ++k) position[k] = k;
  int previous = 0;
  for (const Kidnap& kidnap : kidnaps) {
    Check(kidnap.after_frame >= 1 && kidnap.after_frame < frames,
          "--kidnap K:M needs 1 <= K < frames (" + std::to_string(frames) + "), got K = " +
              std::to_string(kidnap.after_frame));
    Check(kidnap.after_frame > previous, "--kidnap: give the kidnaps in increasing K");
    Check(kidnap.to_position >= 1 && kidnap.to_position <= 100000,
          "--kidnap K:M needs 1 <= M <= 100000, got M = " + std::to_string(kidnap.to_position));
    previous = kidnap.after_frame;
    for (int k = kidnap.after_frame; k < frames; ++k) {
      position[k] = kidnap.to_position - 1 + (k - kidnap.after_frame);
    }
  }
  return position;
}

std::vector<FloorPose> DrivenPath(const std::vector<FloorPose>& positions, const std::vector<int>& position) {
  std::vector<FloorPose> driven;
  if (position.empty()) return driven;
  Rigid3 pose = WorldFromBase(positions[position[0]]);
  driven.push_back(positions[position[0]]);
  for (size_t k = 1; k < position.size(); ++k) {
    // A carry is not driven: its frame's step is the one the robot would
    // have driven, from where it was.
    const int from = position[k] == position[k - 1] + 1 ? position[k - 1] : static_cast<int>(k) - 1;
    const int to = position[k] == position[k - 1] + 1 ? position[k] : static_cast<int>(k);
    pose = pose * (WorldFromBase(positions[from]).Inverse() * WorldFromBase(positions[to]));
    const Matrix3 R = pose.RotationMatrix();
    // WorldFromBase turns about +y by -heading: heading = -atan2(R(0,2), R(0,0)).
    driven.push_back({pose.translation.x(), pose.translation.z(), -Rad2Deg(std::atan2(R(0, 2), R(0, 0)))});
  }
  return driven;
}

std::vector<Rigid3> SimulateOdometry(const std::vector<FloorPose>& truth, double scale, double yaw_scale,
                                     double noise_m, double noise_deg, const Rigid3& odom_from_base0,
                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ULL + 0x0d0);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Rigid3> out;
  if (truth.empty()) return out;
  out.push_back(odom_from_base0);
  for (size_t k = 1; k < truth.size(); ++k) {
    const Rigid3 delta = WorldFromBase(truth[k - 1]).Inverse() * WorldFromBase(truth[k]);
    const Matrix3 R = delta.RotationMatrix();
    const double yaw = std::atan2(R(0, 2), R(0, 0));  // about +y
    const double odo_yaw = yaw_scale * yaw + Deg2Rad(noise_deg) * unit(rng);
    const Vector3 odo_t(scale * delta.translation.x() + noise_m * unit(rng), 0,
                        scale * delta.translation.z() + noise_m * unit(rng));
    out.push_back(out.back() * Rigid3(AxisAngle(Vector3::UnitY(), odo_yaw), odo_t));
  }
  return out;
}

RunSummary GenerateRun(const Site& site, const RunOptions& options, const fs::path& out_dir) {
  Check(options.frames >= 1, "--frames must be >= 1, got " + std::to_string(options.frames));
  Check(options.frames <= 100000, "--frames must be <= 100000");
  Check(options.step_m >= 0 && std::isfinite(options.step_m), "--step must be >= 0 m");
  Check(options.odometry_scale > 0 && std::isfinite(options.odometry_scale), "--odometry-scale must be > 0");
  Check(options.odometry_noise_m >= 0 && options.odometry_noise_deg >= 0, "odometry noise must be >= 0");
  Check(options.drop_fraction >= 0 && options.drop_fraction < 1, "--drop must be in [0, 1)");
  Check(options.clutter_density >= 0, "--clutter must be >= 0");
  Check(options.stripes.inset_m >= 0 && std::isfinite(options.stripes.inset_m), "--stripes must be >= 0");
  Check(options.stripes.width_m > 0 && std::isfinite(options.stripes.width_m), "--stripe-width must be > 0");
  Check(options.initial_correspondences >= 0, "initial correspondences must be >= 0");
  if (options.noise_sigma) Check(*options.noise_sigma >= 0, "--noise must be >= 0");
  if (options.blur_sigma_px) Check(*options.blur_sigma_px >= 0, "--blur must be >= 0");
  if (options.light_factor) Check(*options.light_factor > 0, "--light must be > 0");
  if (options.camera_height_m) Check(*options.camera_height_m > 0, "--camera-height must be > 0");

  Camera camera = site.camera;
  if (options.distortion) camera.distortion = *options.distortion;
  if (auto why = camera.Validate()) throw Error("simulate: bad camera: " + *why);
  CameraMount mount = site.mount;
  if (options.camera_height_m) mount.height_m = *options.camera_height_m;
  if (options.tilt_deg) mount.tilt_deg = *options.tilt_deg;
  RenderOptions render = site.render;
  render.seed = options.seed;
  if (options.noise_sigma) render.noise_sigma = *options.noise_sigma;
  if (options.blur_sigma_px) render.blur_sigma_px = *options.blur_sigma_px;
  if (options.light_factor) render.light_factor = *options.light_factor;

  const SiteModel model = LoadCao(site.model_path);
  SiteModel scene = LoadCao(site.scene_path);
  RunSummary summary;
  summary.directory = out_dir;
  summary.model_vertices = static_cast<int>(model.vertices.size());
  summary.model_edges = static_cast<int>(model.edges.size());
  summary.model_faces = static_cast<int>(model.faces.size());
  summary.clutter_boxes = AddClutter(&scene, site.clutter, options.clutter_density, options.seed);
  summary.stripes = AddBorderStripes(&scene, model, options.stripes);
  summary.scene_faces = static_cast<int>(scene.faces.size());

  if (options.odometry_yaw_scale) {
    Check(*options.odometry_yaw_scale > 0 && std::isfinite(*options.odometry_yaw_scale),
          "--odometry-yaw-scale must be > 0");
  }
  const double step = options.step_m > 0 ? options.step_m : site.step_m;
  // The odometry follows `path`; the camera is where the kidnaps put it.
  const std::vector<int> position = KidnappedPositions(options.frames, options.kidnaps);
  const int positions = 1 + std::max(options.frames - 1, *std::max_element(position.begin(), position.end()));
  const std::vector<FloorPose> all_positions = SamplePath(site.waypoints, positions, step);
  const std::vector<FloorPose> path(all_positions.begin(), all_positions.begin() + options.frames);
  summary.frames = options.frames;

  // Dropped frames: an exact count, never the first (init.yaml refers to it).
  std::mt19937_64 rng(options.seed * 0x9e3779b97f4a7c15ULL + 0xd20);
  std::vector<int> later(options.frames > 1 ? options.frames - 1 : 0);
  std::iota(later.begin(), later.end(), 1);
  std::shuffle(later.begin(), later.end(), rng);
  const int n_drop = static_cast<int>(std::lround(options.drop_fraction * later.size()));
  const std::set<int> dropped(later.begin(), later.begin() + n_drop);
  summary.frames_dropped = n_drop;

  std::error_code ec;
  fs::create_directories(out_dir / "frames", ec);
  Check(!ec && fs::is_directory(out_dir / "frames"), "cannot create " + (out_dir / "frames").string());

  const Renderer renderer(scene, camera, render);
  std::vector<StampedPose> groundtruth, odometry;
  std::ofstream frames_txt(out_dir / "frames.txt");
  Check(static_cast<bool>(frames_txt), "cannot write " + (out_dir / "frames.txt").string());
  frames_txt << "# timestamp path (synthetic run of site " << site.name << ")\n";
  std::vector<Correspondence> init;
  double render_ms = 0;
  long visible_total = 0;
  summary.visible_edges_min = std::numeric_limits<int>::max();
  for (int k = 0; k < options.frames; ++k) {
    const double stamp = k * site.frame_period_s;
    if (dropped.count(k)) continue;
    const Rigid3 world_from_cam = WorldFromCam(all_positions[position[k]], mount);
    const Rigid3 cam_from_world = world_from_cam.Inverse();
    const auto t0 = std::chrono::steady_clock::now();
    const RenderBuffers buffers = renderer.RenderWithBuffers(cam_from_world, k);
    render_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    char name[32];
    std::snprintf(name, sizeof(name), "frames/%04d.png", k + 1);
    Check(cv::imwrite((out_dir / name).string(), buffers.image), std::string("cannot write ") + name);
    frames_txt << std::fixed << std::setprecision(6) << stamp << " " << name << "\n";
    groundtruth.push_back(StampedPose{stamp, world_from_cam});

    std::set<int> visible;
    for (const VisibleEdge& v : VisibleEdges(model, camera, cam_from_world)) visible.insert(v.edge_id);
    const int n_visible = static_cast<int>(visible.size());
    visible_total += n_visible;
    summary.visible_edges_min = std::min(summary.visible_edges_min, n_visible);
    summary.visible_edges_max = std::max(summary.visible_edges_max, n_visible);
    if (k == 0 && options.initial_correspondences > 0) {
      InitialCorrespondenceOptions io;
      io.count = options.initial_correspondences;
      io.noise_px = options.initial_noise_px;
      io.seed = options.seed;
      init = SelectInitialCorrespondences(model, camera, cam_from_world, buffers, io);
    }
    ++summary.frames_written;
  }
  frames_txt.close();
  Check(static_cast<bool>(frames_txt), "write failed: frames.txt");
  summary.visible_edges_mean = static_cast<double>(visible_total) / std::max(1, summary.frames_written);
  summary.render_ms_mean = render_ms / std::max(1, summary.frames_written);
  summary.initial_correspondences = static_cast<int>(init.size());

  // Odometry in a frame of its own: an arbitrary planar pose for the start.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const FloorPose odom_start{5 * u(rng), 5 * u(rng), 180 * u(rng)};
  const std::vector<Rigid3> odom_base = SimulateOdometry(
      DrivenPath(all_positions, position), options.odometry_scale, options.odometry_yaw_scale.value_or(options.odometry_scale),
      options.odometry_noise_m, options.odometry_noise_deg, WorldFromBase(odom_start), options.seed);
  const Rigid3 base_from_cam = BaseFromCam(mount);
  for (int k = 0; k < options.frames; ++k) {
    odometry.push_back(StampedPose{k * site.frame_period_s, odom_base[k] * base_from_cam});
  }

  SaveCamera(camera, out_dir / "camera.yaml");
  WriteCao(model, out_dir / "model.cao");
  WriteTum(groundtruth, out_dir / "groundtruth.txt");
  WriteTum(odometry, out_dir / "odometry.txt");
  const bool has_init = !init.empty();
  if (has_init) WriteCorrespondences(init, out_dir / "init.yaml");

  std::ofstream manifest(out_dir / "sequence.yaml");
  Check(static_cast<bool>(manifest), "cannot write " + (out_dir / "sequence.yaml").string());
  manifest << "# Synthetic run of site '" << site.name << "' (ulysse simulate, seed " << options.seed
           << "); options in simulation.yaml.\n"
           << "camera: camera.yaml\nmodel: model.cao\nframes: frames.txt\ngroundtruth: groundtruth.txt\n"
           << "odometry: odometry.txt\nmotion: planar\nup: [0, 1, 0]\n"
           << "robot_from_cam: " << PoseList(base_from_cam) << "  # the camera mount: height "
           << Num(mount.height_m) << " m, tilt " << Num(mount.tilt_deg) << " deg\n";
  if (has_init) manifest << "initial_correspondences: init.yaml\n";
  if (options.write_initial_pose || !has_init) {
    manifest << "initial_pose: " << PoseList(groundtruth.front().pose) << "  # world_from_cam, true\n";
  }
  manifest.close();
  Check(static_cast<bool>(manifest), "write failed: sequence.yaml");

  std::ofstream meta(out_dir / "simulation.yaml");
  meta << "# How this run was made (ulysse simulate); not read by the tracker.\n"
       << "site: " << site.name << "\nsite_directory: " << site.directory.string() << "\n"
       << "seed: " << options.seed << "\nframes: " << options.frames << "\nstep_m: " << Num(step)
       << "\nframe_period_s: " << Num(site.frame_period_s) << "\nodometry_scale: " << Num(options.odometry_scale)
       << "\nodometry_yaw_scale: " << Num(options.odometry_yaw_scale.value_or(options.odometry_scale))
       << "\nodometry_noise_m: " << Num(options.odometry_noise_m)
       << "\nodometry_noise_deg: " << Num(options.odometry_noise_deg)
       << "\ndrop_fraction: " << Num(options.drop_fraction) << "\ndropped_frames: [";
  bool first = true;
  for (int k : dropped) {
    meta << (first ? "" : ", ") << k + 1;
    first = false;
  }
  meta << "]\nkidnaps: [";
  for (size_t i = 0; i < options.kidnaps.size(); ++i) {
    meta << (i ? ", " : "") << "{after_frame: " << options.kidnaps[i].after_frame
         << ", to_position: " << options.kidnaps[i].to_position << "}";
  }
  meta << "]\nclutter_density: " << Num(options.clutter_density) << "\nclutter_boxes: " << summary.clutter_boxes
       << "\nstripe_inset_m: " << Num(options.stripes.inset_m) << "\nstripe_width_m: " << Num(options.stripes.width_m)
       << "\nstripes: " << summary.stripes
       << "\nnoise_sigma: " << Num(render.noise_sigma) << "\nblur_sigma_px: " << Num(render.blur_sigma_px)
       << "\nlight_factor: " << Num(render.light_factor) << "\ncamera_height_m: " << Num(mount.height_m)
       << "\ntilt_deg: " << Num(mount.tilt_deg) << "\ndistortion: [";
  for (int i = 0; i < 5; ++i) meta << (i ? ", " : "") << Num(camera.distortion[i]);
  meta << "]\nmodel_edges: " << summary.model_edges << "\nmodel_faces: " << summary.model_faces
       << "\nscene_faces: " << summary.scene_faces << "\nvisible_edges_mean: " << Num(summary.visible_edges_mean)
       << "\n";
  return summary;
}

}  // namespace ulysse::sim
