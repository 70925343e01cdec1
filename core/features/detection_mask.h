#pragma once
// Where a detection looks: square tiles of the image, each on or off, and the
// rectangles they make (runs of tiles). The tracker turns on the tiles around
// the model edges it predicts (core/tracking/detection_bands.h); the chain
// detector then filters and suppresses only inside the rectangles, with the
// image's own pixels around them, so that an edge pixel found there is the
// one full-image detection finds.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/geometry/rigid3.h"

namespace ulysse {

class DetectionMask {
 public:
  // All tiles off, for an image of this size.
  void Reset(int width, int height, int tile_px);
  // Turns on every tile that a disc (image pixels) touches.
  void MarkDisc(const Vector2& centre, double radius);
  // Builds regions() from the tiles: call after the last Mark.
  void Finish();

  // Disjoint rectangles covering exactly the tiles that are on, clipped to the image.
  const std::vector<cv::Rect>& regions() const { return regions_; }
  // Share of the image's pixels inside the regions.
  double Coverage() const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_ = 0, height_ = 0, tile_ = 16, tiles_x_ = 0, tiles_y_ = 0;
  std::vector<uint8_t> on_;  // tiles_y_ x tiles_x_
  std::vector<cv::Rect> regions_;
};

}  // namespace ulysse
