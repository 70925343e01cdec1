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

// The rows [top, bottom) that the regions grown by `margin` cover, merged
// where they touch or overlap.
std::vector<std::pair<int, int>> RowStrips(const std::vector<cv::Rect>& regions, int margin, int rows) {
  std::vector<std::pair<int, int>> strips;
  for (const cv::Rect& r : regions) strips.emplace_back(std::max(0, r.y - margin), std::min(rows, r.y + r.height + margin));
  std::sort(strips.begin(), strips.end());
  std::vector<std::pair<int, int>> merged;
  for (const auto& s : strips) {
    if (!merged.empty() && s.first <= merged.back().second) {
      merged.back().second = std::max(merged.back().second, s.second);
    } else {
      merged.push_back(s);
    }
  }
  return merged;
}

// cv::Sobel(src, d, CV_16S, 1, 0 | 0, 1, 3, 1, 0, BORDER_REPLICATE) of the
// pixels in `r` only (exact integers: the same values).
void SobelRegion(const cv::Mat& src, const cv::Rect& r, cv::Mat* dx, cv::Mat* dy) {
  const int cols = src.cols, rows = src.rows;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uchar* a = src.ptr<uchar>(std::max(y - 1, 0));
    const uchar* b = src.ptr<uchar>(y);
    const uchar* c = src.ptr<uchar>(std::min(y + 1, rows - 1));
    short* gx = dx->ptr<short>(y);
    short* gy = dy->ptr<short>(y);
    auto at = [&](int x) {
      const int l = std::max(x - 1, 0), h = std::min(x + 1, cols - 1);
      gx[x] = static_cast<short>((a[h] - a[l]) + 2 * (b[h] - b[l]) + (c[h] - c[l]));
      gy[x] = static_cast<short>((c[l] - a[l]) + 2 * (c[x] - a[x]) + (c[h] - a[h]));
    };
    const int x0 = r.x, x1 = r.x + r.width;
    const int inner0 = std::max(x0, 1), inner1 = std::min(x1, cols - 1);
    if (x0 < inner0) at(x0);
    for (int x = inner0; x < inner1; ++x) {
      gx[x] = static_cast<short>((a[x + 1] - a[x - 1]) + 2 * (b[x + 1] - b[x - 1]) + (c[x + 1] - c[x - 1]));
      gy[x] = static_cast<short>((c[x - 1] - a[x - 1]) + 2 * (c[x] - a[x]) + (c[x + 1] - a[x + 1]));
    }
    for (int x = std::max(inner1, x0); x < x1; ++x) at(x);
  }
}

}  // namespace

bool DetectEdgePoints(const cv::Mat& gray, const DetectorOptions& options, EdgePointBuffers* buffers,
                      EdgePoints* out, const DetectionMask* mask) {
  const bool masked = mask && mask->width() == gray.cols && mask->height() == gray.rows;
  if (options.edge_operator == "canny" && masked) {
    // The suppression needs each region's derivatives and a pixel around
    // them, Sobel the blurred image a pixel around that. OpenCV's blur runs
    // on whole-width strips of rows (a call per small region would cost more
    // than it saves) and reads the image's own rows around them, so the
    // values are the whole image's.
    const cv::Mat* smooth = &gray;
    if (options.blur_sigma > 0) {
      buffers->smooth.create(gray.size(), CV_8UC1);
      for (const auto& [top, bottom] : RowStrips(mask->regions(), 2, gray.rows)) {
        const cv::Rect strip(0, top, gray.cols, bottom - top);
        cv::Mat dst = buffers->smooth(strip);
        cv::GaussianBlur(gray(strip), dst, cv::Size(0, 0), options.blur_sigma, 0, cv::BORDER_REPLICATE);
      }
      smooth = &buffers->smooth;
    }
    out->dx.create(gray.size(), CV_16SC1);
    out->dy.create(gray.size(), CV_16SC1);
    const cv::Rect image(0, 0, gray.cols, gray.rows);
    for (const cv::Rect& r : mask->regions()) {
      SobelRegion(*smooth, (r + cv::Size(2, 2) - cv::Point(1, 1)) & image, &out->dx, &out->dy);
    }
    CannyFromDerivatives(out->dx, out->dy, options.canny_low, options.canny_high, &buffers->canny, &out->edges,
                         &mask->regions());
    return true;
  }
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
