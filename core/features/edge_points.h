#pragma once
// Edge points of the chain detector: Canny (L2 gradient) or Deriche gradients,
// both followed by non-maximum suppression and hysteresis (Canny on the given
// derivatives), plus sub-pixel localisation of each edge pixel.
#include <opencv2/core.hpp>

#include "core/features/canny.h"
#include "core/features/detection_mask.h"
#include "core/features/detector.h"
#include "core/geometry/rigid3.h"

namespace ulysse {

struct EdgePoints {
  cv::Mat edges;   // CV_8UC1, 255 on edge pixels
  cv::Mat dx, dy;  // CV_16SC1 derivatives, 3x3 Sobel units (a step of h gives 4h)
};

// Intermediate images of DetectEdgePoints, kept by the caller from one image
// to the next (with `out`, they are reallocated only when the size changes;
// the Deriche filters still allocate inside OpenCV).
struct EdgePointBuffers {
  cv::Mat smooth;             // the blurred image (canny)
  cv::Mat padded, fx, fy;     // the padded image and its float derivatives (deriche)
  CannyScratch canny;
};

// `gray` is a non-empty CV_8UC1 of at least 3x3. Returns false for an unknown
// options.edge_operator. With a `mask` of the image's size (Canny only; the
// Deriche filters are recursive over whole rows and columns and ignore it),
// edge points only inside its regions, where the derivatives are those of the
// whole image (each region filtered with the image's pixels around it); out's
// derivatives are left undefined farther than a pixel from the regions.
bool DetectEdgePoints(const cv::Mat& gray, const DetectorOptions& options, EdgePointBuffers* buffers,
                      EdgePoints* out, const DetectionMask* mask = nullptr);

// Sub-pixel position of the edge pixel (x, y): parabola through the gradient
// magnitudes across the edge (quantised gradient direction), offset clamped to
// half a pixel. Pixel centres are integer coordinates.
Vector2 SubpixelEdgePoint(const EdgePoints& points, int x, int y);

}  // namespace ulysse
