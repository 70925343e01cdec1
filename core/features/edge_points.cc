#include "core/features/edge_points.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/deriche_filter.hpp>

namespace ulysse {
namespace {

// Factor that brings Deriche derivatives to Sobel units, measured once per
// (alpha, omega) on a synthetic step so that the Canny thresholds keep their
// meaning whatever the operator.
double DericheToSobelScale(double alpha, double omega) {
  static std::mutex mutex;
  static std::map<std::pair<double, double>, double> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find({alpha, omega});
  if (it != cache.end()) return it->second;
  constexpr int kSize = 64;
  constexpr double kStep = 100;
  cv::Mat step(kSize, kSize, CV_8UC1, cv::Scalar(0));
  step.colRange(kSize / 2, kSize).setTo(cv::Scalar(kStep));
  cv::Mat gx;
  cv::ximgproc::GradientDericheX(step, gx, alpha, omega);
  double peak = 0;
  // Only near the step: the borders respond too (zeros beyond the image).
  cv::minMaxLoc(cv::abs(gx.row(kSize / 2).colRange(kSize / 4, 3 * kSize / 4)), nullptr, &peak);
  const double scale = peak > 0 ? 4.0 * kStep / peak : 1.0;
  cache[{alpha, omega}] = scale;
  return scale;
}

inline double Magnitude(const EdgePoints& p, int x, int y) {
  const double gx = p.dx.at<short>(y, x), gy = p.dy.at<short>(y, x);
  return std::sqrt(gx * gx + gy * gy);
}

}  // namespace

bool DetectEdgePoints(const cv::Mat& gray, const DetectorOptions& options, EdgePointBuffers* buffers,
                      EdgePoints* out) {
  if (options.edge_operator == "canny") {
    // The buffer never takes `gray` itself: blurring the next image into it
    // would then alter this caller's image.
    const cv::Mat* smooth = &gray;
    if (options.blur_sigma > 0) {
      cv::GaussianBlur(gray, buffers->smooth, cv::Size(0, 0), options.blur_sigma, 0, cv::BORDER_REPLICATE);
      smooth = &buffers->smooth;
    }
    cv::Sobel(*smooth, out->dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
    cv::Sobel(*smooth, out->dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  } else if (options.edge_operator == "deriche") {
    // The recursive filters see zeros beyond the image, i.e. a step at each
    // border: filter a replicate-padded copy, keep the inside.
    const int pad = std::clamp(static_cast<int>(std::ceil(8.0 / std::max(options.deriche_alpha, 0.1))), 4, 64);
    cv::Mat& padded = buffers->padded;
    cv::Mat& fx = buffers->fx;
    cv::Mat& fy = buffers->fy;
    cv::copyMakeBorder(gray, padded, pad, pad, pad, pad, cv::BORDER_REPLICATE);
    cv::ximgproc::GradientDericheX(padded, fx, options.deriche_alpha, options.deriche_omega);
    cv::ximgproc::GradientDericheY(padded, fy, options.deriche_alpha, options.deriche_omega);
    const cv::Rect inside(pad, pad, gray.cols, gray.rows);
    const double scale = DericheToSobelScale(options.deriche_alpha, options.deriche_omega);
    fx(inside).convertTo(out->dx, CV_16S, scale);
    fy(inside).convertTo(out->dy, CV_16S, scale);
  } else {
    return false;
  }
  CannyFromDerivatives(out->dx, out->dy, options.canny_low, options.canny_high, &buffers->canny, &out->edges);
  return true;
}

Vector2 SubpixelEdgePoint(const EdgePoints& p, int x, int y) {
  const double gx = p.dx.at<short>(y, x), gy = p.dy.at<short>(y, x);
  // Quantise the gradient direction to one of the 8 neighbours (as NMS does).
  int sx = 0, sy = 0;
  const double ax = std::abs(gx), ay = std::abs(gy);
  constexpr double kTan22 = 0.41421356;
  if (ay <= kTan22 * ax) {
    sx = 1;
  } else if (ax <= kTan22 * ay) {
    sy = 1;
  } else {
    sx = 1;
    sy = (gx * gy > 0) ? 1 : -1;
  }
  const int xm = x - sx, ym = y - sy, xp = x + sx, yp = y + sy;
  if (xm < 0 || ym < 0 || xp < 0 || yp < 0 || xm >= p.dx.cols || xp >= p.dx.cols ||
      ym >= p.dx.rows || yp >= p.dx.rows) {
    return Vector2(x, y);
  }
  const double m0 = Magnitude(p, x, y), mm = Magnitude(p, xm, ym), mp = Magnitude(p, xp, yp);
  const double denom = mm - 2 * m0 + mp;
  if (denom >= 0) return Vector2(x, y);  // not a maximum: keep the pixel centre
  const double t = std::clamp(0.5 * (mm - mp) / denom, -0.5, 0.5);
  return Vector2(x + t * sx, y + t * sy);
}

}  // namespace ulysse
