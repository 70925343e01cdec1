// `ulysse simulate`: writes a synthetic run of a built-in site (sim/).
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/cli/cli_util.h"
#include "client/cli/commands.h"
#include "core/base/error.h"
#include "sim/run_generator.h"
#include "sim/site.h"

namespace {

namespace fs = std::filesystem;

struct Options {
  std::string site;
  std::string out;
  std::string sites_dir;
  ulysse::sim::RunOptions run;
  std::optional<double> noise, blur, light, camera_height, tilt;
  std::vector<double> distortion;
  std::vector<double> odometry_noise;
  std::vector<std::string> kidnaps;
  bool quiet = false;
};

// Where built-in sites live: --sites-dir, $ULYSSE_SITES_DIR, then data/sites
// found upwards from the executable (a build tree inside the repository),
// then the data directory known at compile time.
std::vector<fs::path> SiteRoots(const Options& o) {
  std::vector<fs::path> roots;
  if (!o.sites_dir.empty()) roots.emplace_back(o.sites_dir);
  if (const char* env = std::getenv("ULYSSE_SITES_DIR")) roots.emplace_back(env);
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path()) {
      if (fs::is_directory(dir / "data" / "sites", ec)) {
        roots.push_back(dir / "data" / "sites");
        break;
      }
    }
  }
#ifdef ULYSSE_DATA_DIR
  roots.emplace_back(fs::path(ULYSSE_DATA_DIR) / "sites");
#endif
  return roots;
}

int RunSimulate(Options o) {
  if (o.out.empty()) throw ulysse::Error("--out must name a directory");
  if (o.noise) o.run.noise_sigma = o.noise;
  if (o.blur) o.run.blur_sigma_px = o.blur;
  if (o.light) o.run.light_factor = o.light;
  if (o.camera_height) o.run.camera_height_m = o.camera_height;
  if (o.tilt) o.run.tilt_deg = o.tilt;
  if (!o.distortion.empty()) {
    if (o.distortion.size() > 5) throw ulysse::Error("--distortion takes 1 to 5 numbers: k1 [k2 p1 p2 k3]");
    std::array<double, 5> d{0, 0, 0, 0, 0};
    for (size_t i = 0; i < o.distortion.size(); ++i) d[i] = o.distortion[i];
    o.run.distortion = d;
  }
  if (!o.odometry_noise.empty()) {
    if (o.odometry_noise.size() != 2) throw ulysse::Error("--odometry-noise takes 2 numbers: metres degrees");
    o.run.odometry_noise_m = o.odometry_noise[0];
    o.run.odometry_noise_deg = o.odometry_noise[1];
  }
  for (const std::string& k : o.kidnaps) {
    const size_t colon = k.find(':');
    int after = 0, to = 0;
    size_t used_a = 0, used_b = 0;
    try {
      if (colon == std::string::npos) throw std::invalid_argument("no colon");
      after = std::stoi(k.substr(0, colon), &used_a);
      to = std::stoi(k.substr(colon + 1), &used_b);
    } catch (const std::exception&) {
      used_a = 0;
    }
    if (colon == std::string::npos || used_a != colon || used_b != k.size() - colon - 1 || used_b == 0) {
      throw ulysse::Error("--kidnap must be K:M (after frame K the robot is at path position M), got '" + k + "'");
    }
    o.run.kidnaps.push_back({after, to});
  }
  const ulysse::sim::Site site = ulysse::sim::LoadSite(ulysse::sim::FindSite(o.site, SiteRoots(o)));
  const ulysse::sim::RunSummary summary = ulysse::sim::GenerateRun(site, o.run, o.out);
  if (!o.quiet) std::printf("simulate %s -> %s: %s\n", site.name.c_str(), o.out.c_str(), summary.Brief().c_str());
  return ulysse::cli::kExitOk;
}

const bool kRegistered = ulysse::cli::RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("simulate", "Write a synthetic run (images, ground truth, odometry) of a site");
  auto o = std::make_shared<Options>();
  sub->add_option("--site", o->site, "Built-in site name (data/sites/NAME) or a site directory")->required();
  sub->add_option("--out", o->out, "Output sequence directory (created)")->required();
  sub->add_option("--sites-dir", o->sites_dir, "Where to look for built-in sites first");
  sub->add_option("--frames", o->run.frames, "Poses on the path")->capture_default_str()->check(CLI::Range(1, 100000));
  sub->add_option("--step", o->run.step_m, "Metres per frame (0: the site's)")->check(CLI::NonNegativeNumber);
  sub->add_option("--odometry-scale", o->run.odometry_scale, "Odometry relative motion / true motion")
      ->capture_default_str()->check(ulysse::cli::Positive());
  sub->add_option("--odometry-yaw-scale", o->run.odometry_yaw_scale,
                  "Odometry heading change / true heading change (default: --odometry-scale)")
      ->check(ulysse::cli::Positive());
  sub->add_option("--kidnap", o->kidnaps,
                  "K:M: after frame K the robot is carried unseen to path position M (1-based) and drives "
                  "on from there, while the odometry goes on as if not; repeatable, K increasing")
      ->take_all();
  sub->add_option("--odometry-noise", o->odometry_noise, "Per-step odometry noise: metres degrees (default 0.005 0.1)")
      ->expected(2);
  sub->add_option("--seed", o->run.seed, "Seed of everything random")->capture_default_str();
  sub->add_option("--drop", o->run.drop_fraction, "Fraction of frames (after the first) left out")
      ->check(CLI::Range(0.0, 0.99));
  sub->add_option("--noise", o->noise, "Sensor noise std-dev, gray levels (default 2)")->check(CLI::NonNegativeNumber);
  sub->add_option("--blur", o->blur, "Gaussian blur sigma, pixels (default 0.7)")->check(CLI::NonNegativeNumber);
  sub->add_option("--light", o->light, "Lighting factor (< 1 darker; default 1)")->check(ulysse::cli::Positive());
  sub->add_option("--clutter", o->run.clutter_density, "Clutter density factor (0: none; default 1)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--stripes", o->run.stripes.inset_m,
                  "Paint a stripe this far (m) inside every border of the model's faces, rendered only "
                  "(lines parallel to the model edges that are not theirs; default 0: none)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--stripe-width", o->run.stripes.width_m, "Width of the painted stripes, m")
      ->capture_default_str()->check(ulysse::cli::Positive());
  sub->add_option("--distortion", o->distortion, "Override the lens: k1 [k2 p1 p2 k3]")->expected(1, 5);
  sub->add_option("--camera-height", o->camera_height, "Camera height above the floor, m (default: the site's)")
      ->check(ulysse::cli::Positive());
  sub->add_option("--tilt", o->tilt, "Camera tilt, degrees down (default: the site's)");
  sub->add_option("--init-count", o->run.initial_correspondences, "Correspondences wanted in init.yaml")
      ->capture_default_str()->check(CLI::Range(0, 100));
  sub->add_flag("--no-initial-pose", [o](std::int64_t) { o->run.write_initial_pose = false; },
                "Do not write initial_pose in sequence.yaml (init.yaml only)");
  sub->add_flag("--quiet", o->quiet, "Print nothing on success");
  return ulysse::cli::Command{sub, [o] { return RunSimulate(*o); }};
});

}  // namespace
