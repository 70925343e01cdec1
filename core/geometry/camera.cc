#include "core/geometry/camera.h"

#include <cmath>
#include <sstream>

namespace ulysse {

std::optional<std::string> Camera::Validate() const {
  std::ostringstream why;
  auto finite = [](double v) { return std::isfinite(v); };
  if (width <= 0 || height <= 0) {
    why << "image size must be positive, got " << width << "x" << height;
  } else if (!finite(fx) || fx <= 0) {
    why << "fx must be a positive number, got " << fx;
  } else if (!finite(fy) || fy <= 0) {
    why << "fy must be a positive number, got " << fy;
  } else if (!finite(cx) || !finite(cy)) {
    why << "principal point must be finite";
  } else {
    for (double d : distortion) {
      if (!finite(d)) {
        why << "distortion coefficients must be finite";
        break;
      }
    }
  }
  const std::string s = why.str();
  if (s.empty()) return std::nullopt;
  return s;
}

bool Camera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0) return true;
  }
  return false;
}

Matrix3 Camera::K() const {
  Matrix3 k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Vector2 Camera::ProjectIdeal(const Vector3& x_cam) const {
  return Vector2(fx * x_cam.x() / x_cam.z() + cx, fy * x_cam.y() / x_cam.z() + cy);
}

Vector2 Camera::ProjectImage(const Vector3& x_cam) const { return Distort(ProjectIdeal(x_cam)); }

namespace {
// OpenCV's model on normalized coordinates.
Vector2 DistortNormalized(const std::array<double, 5>& d, const Vector2& n) {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y;
  return Vector2(xd, yd);
}
}  // namespace

Vector2 Camera::Distort(const Vector2& ideal_px) const {
  if (!HasDistortion()) return ideal_px;
  const Vector2 n((ideal_px.x() - cx) / fx, (ideal_px.y() - cy) / fy);
  const Vector2 d = DistortNormalized(distortion, n);
  return Vector2(fx * d.x() + cx, fy * d.y() + cy);
}

Vector2 Camera::Undistort(const Vector2& image_px) const {
  if (!HasDistortion()) return image_px;
  const Vector2 target((image_px.x() - cx) / fx, (image_px.y() - cy) / fy);
  // Newton iterations with a numeric Jacobian: converges in a few steps.
  Vector2 n = target;
  for (int it = 0; it < 20; ++it) {
    const Vector2 f = DistortNormalized(distortion, n) - target;
    if (f.norm() < 1e-12) break;
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (DistortNormalized(distortion, n + Vector2(h, 0)) - DistortNormalized(distortion, n)) / h;
    J.col(1) = (DistortNormalized(distortion, n + Vector2(0, h)) - DistortNormalized(distortion, n)) / h;
    const Vector2 step = J.colPivHouseholderQr().solve(f);
    if (!step.allFinite()) break;
    n -= step;
  }
  return Vector2(fx * n.x() + cx, fy * n.y() + cy);
}

Vector3 Camera::Ray(const Vector2& ideal_px) const {
  return Vector3((ideal_px.x() - cx) / fx, (ideal_px.y() - cy) / fy, 1.0);
}

bool Camera::InImage(const Vector2& px, double margin) const {
  return px.x() >= -margin && px.y() >= -margin && px.x() <= width + margin &&
         px.y() <= height + margin;
}

}  // namespace ulysse
