#pragma once
// Pinhole camera with OpenCV's distortion model (k1 k2 p1 p2 k3).
//
// Two pixel frames exist: the *image* (distorted, what the sensor gives) and the
// *ideal* pinhole image (no distortion). Segments are detected in the image and
// their endpoints undistorted into the ideal frame; model edges are projected
// into the ideal frame; all matching and pose errors are measured there.
#include <array>
#include <optional>
#include <string>

#include "core/geometry/rigid3.h"

namespace ulysse {

struct Camera {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3

  // Empty when valid; otherwise what is wrong ("fx must be > 0, got -1").
  std::optional<std::string> Validate() const;
  bool HasDistortion() const;
  Matrix3 K() const;

  // Ideal pinhole projection of a point in the camera frame (z > 0 assumed).
  Vector2 ProjectIdeal(const Vector3& x_cam) const;
  // Projection into the real (distorted) image.
  Vector2 ProjectImage(const Vector3& x_cam) const;
  // Ideal pixel -> image pixel, and its inverse (iterative, exact to ~1e-9 px
  // for the mild distortions of real lenses).
  Vector2 Distort(const Vector2& ideal_px) const;
  Vector2 Undistort(const Vector2& image_px) const;
  // Unit-free ray (x, y, 1) of an ideal pixel in the camera frame.
  Vector3 Ray(const Vector2& ideal_px) const;
  // Inside the image rectangle [0, width] x [0, height], with a margin.
  bool InImage(const Vector2& px, double margin = 0) const;
};

}  // namespace ulysse
