#include "core/estimators/synthetic_lines.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "core/base/error.h"

namespace ulysse {

Camera DefaultSyntheticCamera() {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 320;
  c.cy = 240;
  return c;
}

Eigen::Quaterniond RandomRotation(std::mt19937& rng) {
  // A normalised 4D Gaussian is uniform on S^3, hence a uniform rotation.
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q;
  do {
    q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng));
  } while (q.norm() < 1e-6);
  return q.normalized();
}

namespace {

void Check(bool ok, const std::string& what) {
  if (!ok) throw Error("MakeSyntheticLineProblem: " + what);
}

void ValidateOptions(const SyntheticLineOptions& o) {
  if (const auto why = o.camera.Validate()) Check(false, "invalid camera: " + *why);
  Check(o.num_lines >= 0, "num_lines must be >= 0");
  Check(o.min_depth > 0 && o.max_depth >= o.min_depth, "need 0 < min_depth <= max_depth");
  Check(o.image_margin_px >= 0 && 2 * o.image_margin_px < std::min(o.camera.width, o.camera.height),
        "image_margin_px must leave some image");
  Check(o.min_segment_fraction > 0 && o.max_segment_fraction >= o.min_segment_fraction,
        "need 0 < min_segment_fraction <= max_segment_fraction");
  Check(o.segment_overshoot >= 0, "segment_overshoot must be >= 0");
  Check(o.max_segment_fraction <= 1 + 2 * o.segment_overshoot,
        "max_segment_fraction must be <= 1 + 2 * segment_overshoot");
  Check(o.pixel_noise >= 0, "pixel_noise must be >= 0");
  Check(o.outlier_fraction >= 0 && o.outlier_fraction <= 1, "outlier_fraction must be in [0, 1]");
  Check(o.min_direction_angle_deg >= 0 && o.min_direction_angle_deg < 90,
        "min_direction_angle_deg must be in [0, 90)");
  Check(o.max_tries_per_line > 0, "max_tries_per_line must be > 0");
}

// Camera-frame point seen at a uniform pixel (inside the margin) and depth.
Vector3 RandomVisiblePoint(std::mt19937& rng, const SyntheticLineOptions& o) {
  const double m = o.image_margin_px;
  std::uniform_real_distribution<double> ux(m, o.camera.width - m), uy(m, o.camera.height - m),
      ud(o.min_depth, o.max_depth);
  return o.camera.Ray(Vector2(ux(rng), uy(rng))) * ud(rng);
}

Vector2 RandomImagePoint(std::mt19937& rng, const Camera& camera) {
  std::uniform_real_distribution<double> ux(0, camera.width), uy(0, camera.height);
  return Vector2(ux(rng), uy(rng));
}

}  // namespace

SyntheticLineProblem MakeSyntheticLineProblem(std::mt19937& rng, const SyntheticLineOptions& o) {
  ValidateOptions(o);
  const Camera& cam = o.camera;
  SyntheticLineProblem problem;
  problem.camera = cam;
  if (o.cam_from_world) {
    problem.cam_from_world = *o.cam_from_world;
  } else {
    std::uniform_real_distribution<double> uc(-0.5 * o.scene_extent, 0.5 * o.scene_extent);
    const Rigid3 world_from_cam(RandomRotation(rng), Vector3(uc(rng), uc(rng), uc(rng)));
    problem.cam_from_world = world_from_cam.Inverse();
  }
  const Rigid3 world_from_cam = problem.cam_from_world.Inverse();

  const int n = o.num_lines;
  const int num_outliers = static_cast<int>(std::lround(o.outlier_fraction * n));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  problem.inlier.assign(n, true);
  for (int k = 0; k < num_outliers; ++k) problem.inlier[order[k]] = false;

  const double min_sin = std::sin(Deg2Rad(o.min_direction_angle_deg));
  std::vector<Vector3> directions_cam;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);

  for (int i = 0; i < n; ++i) {
    // The model edge, in the camera frame.
    Vector3 X1, X2;
    bool found = false;
    for (int tries = 0; tries < o.max_tries_per_line && !found; ++tries) {
      X1 = RandomVisiblePoint(rng, o);
      X2 = RandomVisiblePoint(rng, o);
      if ((cam.ProjectIdeal(X1) - cam.ProjectIdeal(X2)).norm() < o.min_edge_px) continue;
      const Vector3 d = (X2 - X1).normalized();
      found = std::all_of(directions_cam.begin(), directions_cam.end(),
                          [&](const Vector3& e) { return d.cross(e).norm() >= min_sin; });
    }
    Check(found, "could not place model edge " + std::to_string(i) + " after " +
                     std::to_string(o.max_tries_per_line) + " tries (options too strict?)");
    directions_cam.push_back((X2 - X1).normalized());

    LineMatch m;
    m.edge_id = i;
    m.P1 = world_from_cam * X1;
    m.P2 = world_from_cam * X2;

    // The noise-free segment: projection of a piece of the (extended) edge.
    found = false;
    for (int tries = 0; tries < o.max_tries_per_line && !found; ++tries) {
      const double f = o.min_segment_fraction +
                       (o.max_segment_fraction - o.min_segment_fraction) * u01(rng);
      const double lo = -o.segment_overshoot, hi = 1 + o.segment_overshoot - f;
      const double a = lo + (hi - lo) * u01(rng), b = a + f;
      const Vector3 A = X1 + a * (X2 - X1), B = X1 + b * (X2 - X1);
      if (A.z() <= 0 || B.z() <= 0) continue;
      m.s1 = cam.ProjectIdeal(A);
      m.s2 = cam.ProjectIdeal(B);
      found = cam.InImage(m.s1) && cam.InImage(m.s2) && (m.s1 - m.s2).norm() >= o.min_segment_px;
    }
    Check(found, "could not place the segment of edge " + std::to_string(i) +
                     " (min_segment_px too large for min_segment_fraction?)");

    if (!problem.inlier[i]) {
      found = false;
      for (int tries = 0; tries < o.max_tries_per_line && !found; ++tries) {
        m.s1 = RandomImagePoint(rng, cam);
        m.s2 = RandomImagePoint(rng, cam);
        found = (m.s1 - m.s2).norm() >= o.min_segment_px;
      }
      Check(found, "could not place an outlier segment");
    }
    if (o.random_segment_orientation && u01(rng) < 0.5) std::swap(m.s1, m.s2);
    problem.noise_free.push_back(m);
    if (problem.inlier[i] && o.pixel_noise > 0) {
      m.s1 += o.pixel_noise * Vector2(noise(rng), noise(rng));
      m.s2 += o.pixel_noise * Vector2(noise(rng), noise(rng));
    }
    problem.matches.push_back(m);
  }
  return problem;
}

}  // namespace ulysse
