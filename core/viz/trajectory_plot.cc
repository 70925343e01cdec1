#include "core/viz/trajectory_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace ulysse {

cv::Mat PlotTopView(const std::vector<std::pair<std::string, std::vector<Vector3>>>& series,
                    const std::vector<cv::Scalar>& colours, const Vector3& up_in) {
  const Vector3 up = up_in.norm() > 0 ? up_in.normalized() : Vector3::UnitY();
  Eigen::Index axis = 0;
  up.cwiseAbs().minCoeff(&axis);
  const Vector3 e1 = (Vector3::Unit(axis) - up * up(axis)).normalized();
  const Vector3 e2 = up.cross(e1);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto& s : series) {
    for (const Vector3& p : s.second) {
      if (!p.allFinite()) continue;
      xmin = std::min(xmin, p.dot(e1));
      xmax = std::max(xmax, p.dot(e1));
      ymin = std::min(ymin, p.dot(e2));
      ymax = std::max(ymax, p.dot(e2));
    }
  }
  if (xmin > xmax) xmin = xmax = ymin = ymax = 0;
  const int W = 800, H = 800, margin = 70;
  double span = std::max({xmax - xmin, ymax - ymin, 1e-3}) * 1.1;
  const double cx = 0.5 * (xmin + xmax), cy = 0.5 * (ymin + ymax);
  const double scale = (W - 2 * margin) / span;
  auto to_px = [&](const Vector3& p) {
    return cv::Point2d(W / 2.0 + (p.dot(e1) - cx) * scale, H / 2.0 - (p.dot(e2) - cy) * scale);
  };
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  // Grid and axes in metres, at a round step.
  const double raw = span / 6;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
  char label[64];
  for (double g = std::ceil((cx - span / 2) / step) * step; g <= cx + span / 2; g += step) {
    const double x = W / 2.0 + (g - cx) * scale;
    cv::line(img, {static_cast<int>(x), margin / 2}, {static_cast<int>(x), H - margin / 2},
             cv::Scalar(225, 225, 225));
    std::snprintf(label, sizeof label, "%.3g", g);
    cv::putText(img, label, {static_cast<int>(x) + 2, H - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(90, 90, 90));
  }
  for (double g = std::ceil((cy - span / 2) / step) * step; g <= cy + span / 2; g += step) {
    const double y = H / 2.0 - (g - cy) * scale;
    cv::line(img, {margin / 2, static_cast<int>(y)}, {W - margin / 2, static_cast<int>(y)},
             cv::Scalar(225, 225, 225));
    std::snprintf(label, sizeof label, "%.3g", g);
    cv::putText(img, label, {4, static_cast<int>(y) - 2}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(90, 90, 90));
  }
  const char* names = "xyz";
  std::snprintf(label, sizeof label, "top view (m): horizontal = world %c-ish, vertical = %c-ish",
                names[std::abs(e1.x()) > 0.5 ? 0 : std::abs(e1.y()) > 0.5 ? 1 : 2],
                names[std::abs(e2.x()) > 0.5 ? 0 : std::abs(e2.y()) > 0.5 ? 1 : 2]);
  cv::putText(img, label, {margin, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0));
  for (size_t k = 0; k < series.size(); ++k) {
    const auto& pts = series[k].second;
    for (size_t i = 1; i < pts.size(); ++i) {
      if (!pts[i - 1].allFinite() || !pts[i].allFinite()) continue;
      cv::line(img, to_px(pts[i - 1]), to_px(pts[i]), colours[k], 2, cv::LINE_AA);
    }
    for (const Vector3& p : pts) {
      if (p.allFinite()) cv::circle(img, to_px(p), 2, colours[k], cv::FILLED, cv::LINE_AA);
    }
    const int ly = 45 + 22 * static_cast<int>(k);
    cv::line(img, {W - 220, ly}, {W - 190, ly}, colours[k], 3);
    cv::putText(img, series[k].first, {W - 182, ly + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0));
  }
  return img;
}

cv::Mat PlotRunTopView(const std::vector<Vector3>& truth, const std::vector<Vector3>& odometry,
                       const std::vector<Vector3>& estimate, const Vector3& up) {
  std::vector<std::pair<std::string, std::vector<Vector3>>> series;
  std::vector<cv::Scalar> colours;
  const auto add = [&](const char* name, const std::vector<Vector3>& points, cv::Scalar colour) {
    if (points.empty()) return;
    series.push_back({name, points});
    colours.push_back(colour);
  };
  add("ground truth", truth, cv::Scalar(0, 160, 0));
  add("odometry", odometry, cv::Scalar(0, 140, 255));
  add("estimate", estimate, cv::Scalar(200, 40, 40));
  return PlotTopView(series, colours, up);
}

}  // namespace ulysse
