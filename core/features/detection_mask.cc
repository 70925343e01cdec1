#include "core/features/detection_mask.h"

#include <algorithm>
#include <cmath>

namespace ulysse {

void DetectionMask::Reset(int width, int height, int tile_px) {
  width_ = std::max(0, width);
  height_ = std::max(0, height);
  tile_ = std::max(1, tile_px);
  tiles_x_ = (width_ + tile_ - 1) / tile_;
  tiles_y_ = (height_ + tile_ - 1) / tile_;
  on_.assign(static_cast<size_t>(tiles_x_) * tiles_y_, 0);
  regions_.clear();
}

void DetectionMask::MarkDisc(const Vector2& centre, double radius) {
  if (!centre.allFinite() || !(radius >= 0)) return;
  // The tiles the disc's bounding square touches whose nearest point is within the radius.
  const int tx0 = std::max(0, static_cast<int>(std::floor((centre.x() - radius) / tile_)));
  const int ty0 = std::max(0, static_cast<int>(std::floor((centre.y() - radius) / tile_)));
  const int tx1 = std::min(tiles_x_ - 1, static_cast<int>(std::floor((centre.x() + radius) / tile_)));
  const int ty1 = std::min(tiles_y_ - 1, static_cast<int>(std::floor((centre.y() + radius) / tile_)));
  const double r2 = radius * radius;
  for (int ty = ty0; ty <= ty1; ++ty) {
    const double dy = std::clamp(centre.y(), double(ty * tile_), double((ty + 1) * tile_)) - centre.y();
    uint8_t* row = &on_[ty * tiles_x_];
    for (int tx = tx0; tx <= tx1; ++tx) {
      const double dx = std::clamp(centre.x(), double(tx * tile_), double((tx + 1) * tile_)) - centre.x();
      if (dx * dx + dy * dy <= r2) row[tx] = 1;
    }
  }
}

void DetectionMask::Finish() {
  regions_.clear();
  // Runs of tiles per tile row; a run with the same columns as one ending in
  // the row above extends that rectangle (fewer, taller rectangles: each
  // costs a few filter calls).
  std::vector<int> open;  // indices in regions_ of the rectangles that reach the row above
  std::vector<int> next;
  for (int ty = 0; ty < tiles_y_; ++ty) {
    next.clear();
    const int y = ty * tile_, h = std::min(tile_, height_ - y);
    for (int tx = 0; tx < tiles_x_;) {
      if (!on_[ty * tiles_x_ + tx]) {
        ++tx;
        continue;
      }
      int end = tx;
      while (end < tiles_x_ && on_[ty * tiles_x_ + end]) ++end;
      const int x = tx * tile_, w = std::min(end * tile_, width_) - x;
      int extended = -1;
      for (int k : open) {
        if (regions_[k].x == x && regions_[k].width == w) extended = k;
      }
      if (extended >= 0) {
        regions_[extended].height += h;
      } else {
        extended = static_cast<int>(regions_.size());
        regions_.emplace_back(x, y, w, h);
      }
      next.push_back(extended);
      tx = end;
    }
    open.swap(next);
  }
}

double DetectionMask::Coverage() const {
  if (width_ == 0 || height_ == 0) return 0;
  double area = 0;
  for (const cv::Rect& r : regions_) area += r.area();
  return area / (static_cast<double>(width_) * height_);
}

}  // namespace ulysse
