// Detection in a mask of tiles (issue 12 §2): the regions are the tiles that
// are on; inside them the derivatives and Canny's suppression are the whole
// image's, so the masked edge pixels are full-image edge pixels.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/features/canny.h"
#include "core/features/detection_mask.h"
#include "core/features/edge_points.h"

namespace ulysse {
namespace {

// Noise, a bright disc, a dark box and a diagonal line: edges of every direction.
cv::Mat TestImage(int seed) {
  cv::Mat image(240, 320, CV_8UC1);
  cv::theRNG().state = static_cast<uint64_t>(seed);
  cv::randu(image, 90, 130);
  cv::circle(image, {100, 120}, 60, cv::Scalar(230), -1);
  cv::rectangle(image, {170, 40}, {300, 200}, cv::Scalar(20), -1);
  cv::line(image, {0, 239}, {319, 0}, cv::Scalar(160), 3);
  return image;
}

bool InRegions(const DetectionMask& mask, int x, int y) {
  for (const cv::Rect& r : mask.regions()) {
    if (r.contains({x, y})) return true;
  }
  return false;
}

TEST(DetectionMask, RegionsAreTheTilesThatAreOnDisjointAndClipped) {
  DetectionMask mask;
  mask.Reset(100, 70, 16);  // the last column and row of tiles are partial
  EXPECT_TRUE(mask.regions().empty());
  mask.Finish();
  EXPECT_EQ(mask.Coverage(), 0.0);
  mask.MarkDisc({8, 8}, 1);      // one tile
  mask.MarkDisc({95, 65}, 2);    // the partial corner tile
  mask.MarkDisc({50, 30}, 12);   // several
  mask.Finish();
  int covered = 0;
  for (int y = 0; y < 70; ++y) {
    for (int x = 0; x < 100; ++x) {
      int n = 0;
      for (const cv::Rect& r : mask.regions()) n += r.contains({x, y});
      ASSERT_LE(n, 1) << x << "," << y;
      covered += n;
    }
  }
  for (const cv::Rect& r : mask.regions()) EXPECT_EQ(r & cv::Rect(0, 0, 100, 70), r);
  EXPECT_TRUE(InRegions(mask, 0, 0));
  EXPECT_TRUE(InRegions(mask, 15, 15));
  EXPECT_FALSE(InRegions(mask, 16, 0));
  EXPECT_TRUE(InRegions(mask, 99, 69));
  EXPECT_TRUE(InRegions(mask, 50, 30));
  EXPECT_TRUE(InRegions(mask, 50 - 12, 30));
  EXPECT_FALSE(InRegions(mask, 8, 40));
  EXPECT_DOUBLE_EQ(mask.Coverage(), covered / 7000.0);
}

TEST(CannyInRegions, TheWholeImageAsOneRegionIsTheUsualCanny) {
  const cv::Mat image = TestImage(3);
  cv::Mat dx, dy;
  cv::Sobel(image, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(image, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  CannyScratch scratch;
  cv::Mat full, regional;
  CannyFromDerivatives(dx, dy, 20, 50, &scratch, &full);
  const std::vector<cv::Rect> whole = {cv::Rect(0, 0, image.cols, image.rows)};
  CannyFromDerivatives(dx, dy, 20, 50, &scratch, &regional, &whole);
  EXPECT_GT(cv::countNonZero(full), 500);
  EXPECT_EQ(cv::countNonZero(full != regional), 0);
}

TEST(EdgePointsInMask, DerivativesAndEdgesInsideTheRegionsAreTheWholeImages) {
  const cv::Mat image = TestImage(5);
  DetectorOptions options;  // canny, blur 0.7
  EdgePointBuffers buffers;
  EdgePoints full, masked;
  ASSERT_TRUE(DetectEdgePoints(image, options, &buffers, &full));
  DetectionMask mask;
  mask.Reset(image.cols, image.rows, 8);
  // Bands across the disc's rim, the box's left side, the line and the image border.
  for (int y = 0; y < image.rows; y += 4) mask.MarkDisc({170, double(y)}, 10);
  for (int x = 0; x < image.cols; x += 4) mask.MarkDisc({double(x), 120}, 6);
  mask.MarkDisc({0, 0}, 20);
  mask.MarkDisc({319, 239}, 20);
  mask.Finish();
  ASSERT_GT(mask.Coverage(), 0.05);
  ASSERT_LT(mask.Coverage(), 0.5);
  EdgePointBuffers masked_buffers;
  ASSERT_TRUE(DetectEdgePoints(image, options, &masked_buffers, &masked, &mask));
  // A full-image edge component (8-connected) that lies in the regions has
  // its strong seed there too: masked detection finds all of it.
  cv::Mat labels;
  const int components = cv::connectedComponents(full.edges, labels, 8, CV_32S);
  std::vector<uint8_t> leaves(components, 0);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (full.edges.at<uchar>(y, x) && !InRegions(mask, x, y)) leaves[labels.at<int>(y, x)] = 1;
    }
  }
  int edges_inside = 0, found = 0, whole_components = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (!InRegions(mask, x, y)) {
        ASSERT_EQ(masked.edges.at<uchar>(y, x), 0) << "an edge outside the mask at " << x << "," << y;
        continue;
      }
      ASSERT_EQ(masked.dx.at<short>(y, x), full.dx.at<short>(y, x)) << x << "," << y;
      ASSERT_EQ(masked.dy.at<short>(y, x), full.dy.at<short>(y, x)) << x << "," << y;
      if (masked.edges.at<uchar>(y, x)) {
        ASSERT_NE(full.edges.at<uchar>(y, x), 0) << "not a full-image edge pixel: " << x << "," << y;
      }
      if (full.edges.at<uchar>(y, x) && !leaves[labels.at<int>(y, x)]) {
        ASSERT_NE(masked.edges.at<uchar>(y, x), 0) << "missed in a component inside the mask: " << x << "," << y;
        ++whole_components;
      }
      edges_inside += full.edges.at<uchar>(y, x) != 0;
      found += masked.edges.at<uchar>(y, x) != 0;
    }
  }
  // Only pixels whose link to a strong one leaves the mask may be missing.
  EXPECT_GT(whole_components, 100);
  EXPECT_GT(found, whole_components);
  EXPECT_LE(found, edges_inside);
  EXPECT_GT(found, 0.9 * edges_inside) << found << " of " << edges_inside;
}

}  // namespace
}  // namespace ulysse
