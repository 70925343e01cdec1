#include "sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/base/error.h"

namespace ulysse::sim {
namespace {

constexpr double kNearPlane = 0.02;  // metres

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double Unit(std::uint64_t h) { return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0); }

// Value noise in [0, 1] on a unit lattice, smooth between lattice points.
double ValueNoise(std::uint64_t key, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  auto lattice = [key](std::int64_t i, std::int64_t j) {
    return Unit(SplitMix(key ^ SplitMix(static_cast<std::uint64_t>(i) * 0x632be59bd9b4e019ULL +
                                        static_cast<std::uint64_t>(j))));
  };
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const double a = lattice(ix, iy), b = lattice(ix + 1, iy);
  const double c = lattice(ix, iy + 1), d = lattice(ix + 1, iy + 1);
  return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

// Sutherland-Hodgman against z >= near.
std::vector<Vector3> ClipNear(const std::vector<Vector3>& poly) {
  std::vector<Vector3> out;
  const size_t n = poly.size();
  for (size_t k = 0; k < n; ++k) {
    const Vector3& a = poly[k];
    const Vector3& b = poly[(k + 1) % n];
    const bool ina = a.z() >= kNearPlane, inb = b.z() >= kNearPlane;
    if (ina) out.push_back(a);
    if (ina != inb) {
      const double s = (kNearPlane - a.z()) / (b.z() - a.z());
      out.push_back(a + s * (b - a));
    }
  }
  return out;
}

}  // namespace

float RenderBuffers::DepthAt(const Vector2& ideal_px) const {
  const int i = static_cast<int>(std::lround((ideal_px.x() - origin.x) * supersample));
  const int j = static_cast<int>(std::lround((ideal_px.y() - origin.y) * supersample));
  if (depth.empty() || i < 0 || j < 0 || i >= depth.cols || j >= depth.rows) {
    return std::numeric_limits<float>::infinity();
  }
  return depth.at<float>(j, i);
}

Renderer::Renderer(const SiteModel& scene, const Camera& camera, const RenderOptions& options)
    : scene_(scene), camera_(camera), options_(options) {
  if (auto why = camera.Validate()) throw Error("renderer: bad camera: " + *why);
  if (options_.supersample < 1 || options_.supersample > 4) {
    throw Error("renderer: supersample must be 1..4, got " + std::to_string(options_.supersample));
  }
  const int ss = options_.supersample;

  // Per-face constants: plane, in-plane axes for the texture, albedo.
  for (size_t f = 0; f < scene_.faces.size(); ++f) {
    const ModelFace& face = scene_.faces[f];
    if (face.vertices.size() < 3) continue;
    FaceData d;
    for (int v : face.vertices) d.points.push_back(scene_.vertices.at(v));
    d.normal = face.normal.norm() > 0 ? face.normal.normalized() : Vector3::UnitY();
    d.offset = d.normal.dot(d.points[0]);
    const Vector3 helper = std::abs(d.normal.y()) < 0.9 ? Vector3::UnitY() : Vector3::UnitX();
    d.axis_u = d.normal.cross(helper).normalized();
    d.axis_v = d.normal.cross(d.axis_u);
    d.key = SplitMix(options_.seed * 0x9e3779b97f4a7c15ULL + f + 1);
    d.albedo = options_.albedo_min + (options_.albedo_max - options_.albedo_min) * Unit(SplitMix(d.key));
    d.floor = d.normal.y() > 0.999 && std::abs(d.offset) < 0.005;
    faces_.push_back(std::move(d));
  }

  // The ideal pixel each image pixel sees; the canvas covers all of them.
  const int w = camera_.width, h = camera_.height;
  cv::Mat ideal_x(h, w, CV_32FC1), ideal_y(h, w, CV_32FC1);
  double min_x = -1, min_y = -1, max_x = w, max_y = h;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Vector2 p = camera_.Undistort(Vector2(u, v));
      ideal_x.at<float>(v, u) = static_cast<float>(p.x());
      ideal_y.at<float>(v, u) = static_cast<float>(p.y());
      if (std::isfinite(p.x()) && std::isfinite(p.y())) {
        min_x = std::min(min_x, p.x());
        max_x = std::max(max_x, p.x());
        min_y = std::min(min_y, p.y());
        max_y = std::max(max_y, p.y());
      }
    }
  }
  // A wild distortion must not make a huge canvas: at most 3x the image.
  min_x = std::max(min_x, -1.0 * w);
  max_x = std::min(max_x, 2.0 * w);
  min_y = std::max(min_y, -1.0 * h);
  max_y = std::min(max_y, 2.0 * h);
  const int cw = static_cast<int>(std::ceil(max_x) - std::floor(min_x)) + 4;
  const int ch = static_cast<int>(std::ceil(max_y) - std::floor(min_y)) + 4;
  origin_ = cv::Point2d(std::floor(min_x) - 2, std::floor(min_y) - 2);
  canvas_ = cv::Size(cw * ss, ch * ss);
  // After the area downsampling, canvas pixel k is centred on ideal origin + k + (ss-1)/(2 ss).
  const double shift = (ss - 1) / (2.0 * ss);
  map_x_ = ideal_x - static_cast<float>(origin_.x + shift);
  map_y_ = ideal_y - static_cast<float>(origin_.y + shift);
}

cv::Mat Renderer::Render(const Rigid3& cam_from_world, int frame_index) const {
  return RenderWithBuffers(cam_from_world, frame_index).image;
}

RenderBuffers Renderer::RenderWithBuffers(const Rigid3& cam_from_world, int frame_index) const {
  const int ss = options_.supersample;
  const Matrix3 R = cam_from_world.RotationMatrix();
  const Vector3 t = cam_from_world.translation;
  const Vector3 centre = -(R.transpose() * t);
  const double fx = camera_.fx, fy = camera_.fy, cx = camera_.cx, cy = camera_.cy;
  const double ox = origin_.x, oy = origin_.y;

  cv::Mat inv_depth(canvas_, CV_32FC1, cv::Scalar(0));
  cv::Mat face_id(canvas_, CV_32SC1, cv::Scalar(-1));
  struct Plane { double a, b, c; };  // inverse depth = a i + b j + c at canvas pixel (i, j)
  std::vector<Plane> planes(faces_.size(), Plane{0, 0, 0});

  for (size_t f = 0; f < faces_.size(); ++f) {
    const FaceData& face = faces_[f];
    const Vector3 n_c = R * face.normal;
    const double d_c = face.offset + n_c.dot(t);
    if (std::abs(d_c) < 1e-9) continue;  // seen edge-on
    Plane pl{n_c.x() / (fx * ss * d_c), n_c.y() / (fy * ss * d_c),
             (n_c.x() * (ox - cx) / fx + n_c.y() * (oy - cy) / fy + n_c.z()) / d_c};
    planes[f] = pl;
    std::vector<Vector3> cam;
    cam.reserve(face.points.size());
    for (const Vector3& p : face.points) cam.push_back(R * p + t);
    cam = ClipNear(cam);
    if (cam.size() < 3) continue;
    std::vector<Vector2> px;
    px.reserve(cam.size());
    for (const Vector3& p : cam) {
      px.emplace_back((fx * p.x() / p.z() + cx - ox) * ss, (fy * p.y() / p.z() + cy - oy) * ss);
    }
    // Fan triangulation: faces are convex planar polygons.
    for (size_t k = 1; k + 1 < px.size(); ++k) {
      const Vector2 &a = px[0], &b = px[k], &c = px[k + 1];
      const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      if (std::abs(area) < 1e-12) continue;
      const double sign = area > 0 ? 1.0 : -1.0;
      const int i0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
      const int i1 = std::min(canvas_.width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
      const int j0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
      const int j1 = std::min(canvas_.height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
      auto edge = [sign](const Vector2& p, const Vector2& q, double x, double y) {
        return sign * ((q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x()));
      };
      for (int j = j0; j <= j1; ++j) {
        float* zrow = inv_depth.ptr<float>(j);
        int* frow = face_id.ptr<int>(j);
        for (int i = i0; i <= i1; ++i) {
          if (edge(a, b, i, j) < 0 || edge(b, c, i, j) < 0 || edge(c, a, i, j) < 0) continue;
          const float iz = static_cast<float>(pl.a * i + pl.b * j + pl.c);
          if (iz > zrow[i]) {
            zrow[i] = iz;
            frow[i] = static_cast<int>(f);
          }
        }
      }
    }
  }

  // Per-face shade of this frame: the side facing the camera is lit.
  Vector3 light = -options_.light_direction;
  if (light.norm() > 0) light.normalize();
  std::vector<double> shade(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    const FaceData& face = faces_[f];
    Vector3 n = face.normal;
    if (n.dot(centre) < face.offset) n = -n;
    shade[f] = face.albedo * (options_.ambient + options_.diffuse * std::max(0.0, n.dot(light))) *
               options_.light_factor;
  }

  cv::Mat canvas(canvas_, CV_32FC1);
  const Matrix3 Rt = R.transpose();
  const double cell = std::max(1e-3, options_.texture_cell_m);
  const double tile = options_.floor_tile_m;
  const double seam = options_.floor_seam_width_m / std::max(1e-6, tile);
  for (int j = 0; j < canvas_.height; ++j) {
    const float* zrow = inv_depth.ptr<float>(j);
    const int* frow = face_id.ptr<int>(j);
    float* out = canvas.ptr<float>(j);
    const double ry = (j / static_cast<double>(ss) + oy - cy) / fy;
    for (int i = 0; i < canvas_.width; ++i) {
      const int f = frow[i];
      if (f < 0) {
        out[i] = static_cast<float>(255.0 * options_.background * options_.light_factor);
        continue;
      }
      const FaceData& face = faces_[f];
      const double rx = (i / static_cast<double>(ss) + ox - cx) / fx;
      const double z = 1.0 / zrow[i];
      const Vector3 world = Rt * (Vector3(rx * z, ry * z, z) - t);
      double g = shade[f];
      if (options_.texture_amplitude > 0) {
        const double u = world.dot(face.axis_u) / cell, v = world.dot(face.axis_v) / cell;
        const double noise = 0.65 * ValueNoise(face.key, u, v) + 0.35 * ValueNoise(face.key + 7, 2.7 * u, 2.7 * v);
        g *= 1.0 + options_.texture_amplitude * 2.0 * (noise - 0.5);
      }
      if (face.floor && tile > 0) {
        const double a = world.x() / tile - std::floor(world.x() / tile);
        const double b = world.z() / tile - std::floor(world.z() / tile);
        if (a < seam || b < seam) g *= 1.0 - options_.floor_seam_darkening;
      }
      out[i] = static_cast<float>(255.0 * g);
    }
  }

  RenderBuffers buffers;
  buffers.origin = origin_;
  buffers.supersample = ss;
  buffers.depth = cv::Mat(canvas_, CV_32FC1);
  for (int j = 0; j < canvas_.height; ++j) {
    const float* zrow = inv_depth.ptr<float>(j);
    float* drow = buffers.depth.ptr<float>(j);
    for (int i = 0; i < canvas_.width; ++i) {
      drow[i] = zrow[i] > 0 ? 1.0f / zrow[i] : std::numeric_limits<float>::infinity();
    }
  }

  cv::Mat ideal = canvas;
  if (ss > 1) cv::resize(canvas, ideal, cv::Size(canvas_.width / ss, canvas_.height / ss), 0, 0, cv::INTER_AREA);
  cv::Mat image;
  cv::remap(ideal, image, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  if (options_.blur_sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), options_.blur_sigma_px);
  if (options_.noise_sigma > 0) {
    cv::Mat noise(image.size(), CV_32FC1);
    cv::RNG rng(SplitMix(options_.seed * 0x2545f4914f6cdd1dULL + static_cast<std::uint64_t>(frame_index) + 17));
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma);
    image += noise;
  }
  image.convertTo(buffers.image, CV_8UC1);  // saturating
  return buffers;
}

}  // namespace ulysse::sim
