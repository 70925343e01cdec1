#include "core/features/edge_chains.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace ulysse {
namespace {

enum : uint8_t { kBackground = 0, kFree = 1, kVisited = 2, kBlocked = 3 };

}  // namespace

void ChainEdgePixels(const cv::Mat& edges, int min_pixels, ChainScratch* scratch, EdgeCurves* curves,
                     const std::vector<cv::Rect>* regions) {
  curves->points.clear();
  curves->starts.clear();
  if (edges.empty() || edges.type() != CV_8UC1) return;
  // One pixel of background all around: neighbour access needs no bounds checks.
  const int w = edges.cols + 2, h = edges.rows + 2;
  std::vector<uint8_t>& state = scratch->state;
  state.assign(static_cast<size_t>(w) * h, kBackground);
  // Edge pixels are a few percent of the image: list them (in raster order)
  // in the one pass over it (or its regions), and visit only them afterwards.
  std::vector<int>& pixels = scratch->pixels;
  pixels.clear();
  auto scan = [&](int y, int x0, int x1) {
    const uchar* row = edges.ptr<uchar>(y);
    const int base = (y + 1) * w + 1;
    uint8_t* out = &state[base];
    int x = x0;
    // Whole zero words are skipped 8 pixels at a time.
    for (; x + 8 <= x1; x += 8) {
      uint64_t word;
      std::memcpy(&word, row + x, sizeof word);
      if (word == 0) continue;
      for (int k = x; k < x + 8; ++k) {
        if (row[k]) {
          out[k] = kFree;
          pixels.push_back(base + k);
        }
      }
    }
    for (; x < x1; ++x) {
      if (row[x]) {
        out[x] = kFree;
        pixels.push_back(base + x);
      }
    }
  };
  if (regions) {
    // Row by row, each row's regions from left to right: raster order, as
    // over the whole image.
    std::vector<cv::Rect>& sorted = scratch->regions;
    sorted.clear();
    const cv::Rect image(0, 0, edges.cols, edges.rows);
    for (const cv::Rect& r : *regions) {
      if (!(r & image).empty()) sorted.push_back(r & image);
    }
    std::sort(sorted.begin(), sorted.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.x < b.x; });
    for (int y = 0; y < edges.rows; ++y) {
      for (const cv::Rect& r : sorted) {
        if (y >= r.y && y < r.y + r.height) scan(y, r.x, r.x + r.width);
      }
    }
  } else {
    for (int y = 0; y < edges.rows; ++y) scan(y, 0, edges.cols);
  }
  // Neighbours in circular order (for the crossing number) ...
  const int ring[8] = {-w, -w + 1, 1, w + 1, w, w - 1, -1, -w - 1};
  // ... and in walking order: 4-neighbours first, so staircases are followed
  // pixel by pixel instead of cutting their corners and orphaning them.
  const int walk[8] = {1, -1, w, -w, w + 1, w - 1, -w + 1, -w - 1};

  std::vector<int>& junctions = scratch->junctions;
  junctions.clear();
  for (int i : pixels) {
    int crossings = 0;
    bool a = state[i + ring[7]] != kBackground;
    for (int k = 0; k < 8; ++k) {
      const bool b = state[i + ring[k]] != kBackground;
      crossings += (!a && b);
      a = b;
    }
    if (crossings >= 3) junctions.push_back(i);
  }
  for (int i : junctions) {
    state[i] = kBlocked;
    for (int k = 0; k < 8; ++k)
      if (state[i + ring[k]] != kBackground) state[i + ring[k]] = kBlocked;
  }

  auto step = [&](int from) {
    for (int k = 0; k < 8; ++k) {
      const int j = from + walk[k];
      if (state[j] == kFree) return j;
    }
    return -1;
  };
  std::vector<int>& forward = scratch->forward;
  std::vector<int>& backward = scratch->backward;
  for (int start : pixels) {
    if (state[start] != kFree) continue;
    state[start] = kVisited;
    forward.assign(1, start);
    for (int j = step(start); j >= 0; j = step(j)) {
      state[j] = kVisited;
      forward.push_back(j);
    }
    backward.clear();
    for (int j = step(start); j >= 0; j = step(j)) {
      state[j] = kVisited;
      backward.push_back(j);
    }
    if (static_cast<int>(forward.size() + backward.size()) < min_pixels) continue;
    curves->starts.push_back(static_cast<int>(curves->points.size()));
    for (auto it = backward.rbegin(); it != backward.rend(); ++it)
      curves->points.emplace_back(*it % w - 1, *it / w - 1);
    for (int j : forward) curves->points.emplace_back(j % w - 1, j / w - 1);
  }
}

}  // namespace ulysse
