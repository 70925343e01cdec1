#pragma once
// Renders a site's scene (its planar faces) into the gray image a camera would
// give: z-buffered flat-shaded faces with a fixed per-face texture, floor tile
// seams, lens distortion, blur and sensor noise. Synthetic data only: nothing
// of the tracker depends on it.
//
// Faces are rasterized in the *ideal* (pinhole) frame on a canvas large enough
// to hold every ideal pixel the real image sees, then remapped into the
// distorted image with the camera's exact Undistort per image pixel, so that
// the straight model edges are curved in the image just as the camera's
// distortion model says.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry/camera.h"
#include "core/scene/site_model.h"

namespace ulysse::sim {

struct RenderOptions {
  // Lighting: a directional light (the direction the light travels, world
  // frame) plus ambient. A face's gray is albedo * (ambient + diffuse *
  // max(0, n . -light)) * light_factor, n turned towards the camera.
  Vector3 light_direction{0.35, -1.0, -0.55};
  double ambient = 0.45;
  double diffuse = 0.55;
  double light_factor = 1.0;  // < 1 darkens the whole scene (dim plant lighting)
  // Per-face albedo, drawn once per face from the seed (uniform in the range):
  // adjacent faces usually differ, sometimes barely (low-contrast edges).
  double albedo_min = 0.3;
  double albedo_max = 0.9;
  // Mild low-frequency texture, fixed on each face (so consistent across
  // frames): relative amplitude and the size of its cells in metres.
  double texture_amplitude = 0.08;
  double texture_cell_m = 0.2;
  // Seams of floor tiles on faces lying on the floor (y = 0, normal +y); 0 = none.
  double floor_tile_m = 0.6;
  double floor_seam_width_m = 0.012;
  double floor_seam_darkening = 0.25;
  double background = 0.08;  // where no face is hit (0..1)
  // Image formation.
  int supersample = 1;        // canvas pixels per ideal pixel and axis (2: anti-aliased, ~4x slower)
  double blur_sigma_px = 0.7;  // Gaussian blur of the optics; 0 = none
  double noise_sigma = 2.0;    // sensor noise, gray levels (0..255); 0 = none
  std::uint64_t seed = 1;      // albedo and texture; the noise of frame k uses seed and k
};

// What a render saw, for placing ground-truth correspondences: the z-buffer
// in the ideal frame (depth along the optical axis, metres; +inf where no face).
struct RenderBuffers {
  cv::Mat image;       // CV_8UC1, camera.width x camera.height
  cv::Mat depth;       // CV_32FC1 canvas
  cv::Point2d origin;  // ideal pixel of canvas pixel (0, 0)
  int supersample = 1;
  // Depth at an ideal pixel (nearest canvas pixel); +inf outside the canvas.
  float DepthAt(const Vector2& ideal_px) const;
};

class Renderer {
 public:
  // `scene` is copied. Building precomputes the distortion remap (a few ms to
  // a few tens of ms); Render is then const and thread-safe.
  Renderer(const SiteModel& scene, const Camera& camera, const RenderOptions& options = {});

  // The image at `cam_from_world`; deterministic in (options.seed, frame_index).
  cv::Mat Render(const Rigid3& cam_from_world, int frame_index = 0) const;
  RenderBuffers RenderWithBuffers(const Rigid3& cam_from_world, int frame_index = 0) const;

  const Camera& camera() const { return camera_; }
  const RenderOptions& options() const { return options_; }
  const SiteModel& scene() const { return scene_; }

 private:
  struct FaceData {
    std::vector<Vector3> points;  // world
    Vector3 normal, axis_u, axis_v;
    double offset = 0;  // normal . x = offset on the face's plane
    double albedo = 0.5;
    std::uint64_t key = 0;
    bool floor = false;
  };
  SiteModel scene_;
  Camera camera_;
  RenderOptions options_;
  std::vector<FaceData> faces_;
  cv::Point2d origin_;
  cv::Size canvas_;
  cv::Mat map_x_, map_y_;  // image pixel -> canvas pixel (empty without distortion and supersampling)
};

}  // namespace ulysse::sim
