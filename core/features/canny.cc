#include "core/features/canny.h"

#include <algorithm>
#include <cstring>
#include <utility>

namespace ulysse {
namespace {

enum : uint8_t { kMaybe = 0, kNot = 1, kEdge = 2 };

// Sector of the gradient direction, in fixed point: tan(22.5 deg) << 15.
constexpr int kShift = 15;
constexpr int kTan22 = static_cast<int>(0.4142135623730950488 * (1 << kShift) + 0.5);

// Non-maximum suppression of one rectangle into the map (mapstep = cols + 2,
// one border pixel all around), strong maxima pushed on the stack.
void SuppressRegion(const cv::Mat& dx, const cv::Mat& dy, const cv::Rect& r, int low, int high,
                    CannyScratch* scratch) {
  const int rows = dx.rows, cols = dx.cols;
  const ptrdiff_t mapstep = cols + 2;
  uint8_t* map = scratch->map.data();
  std::vector<int>& stack = scratch->stack;
  // Rows above, at and below the one being suppressed, indexed by image
  // column + 1; zero beyond the image.
  int* mag_rows[3] = {scratch->magnitude.data(), scratch->magnitude.data() + mapstep,
                      scratch->magnitude.data() + 2 * mapstep};
  const int x0 = r.x, x1 = r.x + r.width;
  const int m0 = std::max(0, x0 - 1), m1 = std::min(cols, x1 + 1);
  auto fill = [&](int* ring_row, int y) {
    int* norm = ring_row + 1;
    norm[x0 - 1] = norm[x1] = 0;
    if (y < 0 || y >= rows) {
      std::memset(norm + m0, 0, (m1 - m0) * sizeof(int));
      return;
    }
    const short* gx = dx.ptr<short>(y);
    const short* gy = dy.ptr<short>(y);
    for (int j = m0; j < m1; ++j) norm[j] = int(gx[j]) * gx[j] + int(gy[j]) * gy[j];
  };
  fill(mag_rows[0], r.y - 1);
  fill(mag_rows[1], r.y);
  for (int i = r.y; i < r.y + r.height; ++i) {
    fill(mag_rows[2], i + 1);
    uint8_t* out = map + mapstep * (i + 1) + 1;
    const int* mag = mag_rows[1] + 1;
    const ptrdiff_t below = mag_rows[2] - mag_rows[1], above = mag_rows[0] - mag_rows[1];
    const short* gx = dx.ptr<short>(i);
    const short* gy = dy.ptr<short>(i);
    bool left_pushed = false;
    for (int j = x0; j < x1; ++j) {
      // Most pixels are far from any edge: a run of 8 weak ones at once.
      if (j + 8 <= x1) {
        bool any = false;
        for (int k = 0; k < 8; ++k) any |= mag[j + k] > low;
        if (!any) {
          std::memset(out + j, kNot, 8);
          left_pushed = false;
          j += 7;
          continue;
        }
      }
      const int m = mag[j];
      bool maximum = false;
      if (m > low) {
        const int xs = gx[j], ys = gy[j];
        const int x = std::abs(xs), y = std::abs(ys) << kShift;
        const int tg22x = x * kTan22;
        if (y < tg22x) {
          maximum = m > mag[j - 1] && m >= mag[j + 1];
        } else {
          const int tg67x = tg22x + (x << (kShift + 1));
          if (y > tg67x) {
            maximum = m > mag[j + above] && m >= mag[j + below];
          } else {
            const int s = (xs ^ ys) < 0 ? -1 : 1;
            maximum = m > mag[j + above - s] && m > mag[j + below + s];
          }
        }
      }
      if (!maximum) {
        left_pushed = false;
        out[j] = kNot;
        continue;
      }
      // A strong maximum seeds the growth, unless a neighbour already does
      // (it reaches this one anyway).
      if (!left_pushed && m > high && out[j - mapstep] != kEdge) {
        out[j] = kEdge;
        stack.push_back(static_cast<int>(out + j - map));
        left_pushed = true;
      } else {
        out[j] = kMaybe;
      }
    }
    std::rotate(mag_rows, mag_rows + 1, mag_rows + 3);
  }
}

}  // namespace

void CannyFromDerivatives(const cv::Mat& dx, const cv::Mat& dy, double low_threshold, double high_threshold,
                          CannyScratch* scratch, cv::Mat* edges, const std::vector<cv::Rect>* regions) {
  const int rows = dx.rows, cols = dx.cols;
  edges->create(rows, cols, CV_8UC1);
  // Squared thresholds compared with squared magnitudes, rounded as cv::Canny does.
  double low_sq = std::min(32767.0, low_threshold), high_sq = std::min(32767.0, high_threshold);
  if (low_sq > high_sq) std::swap(low_sq, high_sq);
  if (low_sq > 0) low_sq *= low_sq;
  if (high_sq > 0) high_sq *= high_sq;
  const int low = cvFloor(low_sq), high = cvFloor(high_sq);

  const ptrdiff_t mapstep = cols + 2;
  scratch->map.resize(static_cast<size_t>(mapstep) * (rows + 2));
  scratch->magnitude.resize(3 * static_cast<size_t>(mapstep));
  scratch->stack.clear();
  uint8_t* map = scratch->map.data();
  // Outside the regions (and on the border) nothing is an edge.
  std::memset(map, kNot, scratch->map.size());
  const cv::Rect image(0, 0, cols, rows);
  if (regions) {
    for (const cv::Rect& r : *regions) {
      const cv::Rect inside = r & image;
      if (!inside.empty()) SuppressRegion(dx, dy, inside, low, high, scratch);
    }
  } else {
    SuppressRegion(dx, dy, image, low, high, scratch);
  }

  // Hysteresis: every candidate 8-connected to a strong one is an edge.
  std::vector<int>& stack = scratch->stack;
  const ptrdiff_t ring[8] = {-1, 1, -mapstep - 1, -mapstep, -mapstep + 1, mapstep - 1, mapstep, mapstep + 1};
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    for (const ptrdiff_t d : ring) {
      if (map[k + d] == kMaybe) {
        map[k + d] = kEdge;
        stack.push_back(static_cast<int>(k + d));
      }
    }
  }
  auto write = [&](const cv::Rect& r) {
    for (int i = r.y; i < r.y + r.height; ++i) {
      const uint8_t* in = map + mapstep * (i + 1) + 1;
      uchar* row = edges->ptr<uchar>(i);
      for (int j = r.x; j < r.x + r.width; ++j) row[j] = static_cast<uchar>(-(in[j] >> 1));
    }
  };
  if (regions) {
    edges->setTo(0);  // nothing outside the regions
    for (const cv::Rect& r : *regions) write(r & image);
  } else {
    write(image);
  }
}

}  // namespace ulysse
