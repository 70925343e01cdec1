// CannyFromDerivatives gives exactly cv::Canny's edge pixels (L2 gradient,
// the same derivatives), whatever the image, size and thresholds, and reuses
// its buffers.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/features/canny.h"

namespace ulysse {
namespace {

// Blurred noise with a few shapes: edges of every direction, junctions,
// plateaus of equal magnitude (ties in the non-maximum suppression).
cv::Mat TestImage(cv::Size size, int seed, double blur) {
  cv::Mat image(size, CV_8UC1);
  cv::theRNG().state = static_cast<uint64_t>(seed);
  cv::randu(image, 0, 256);
  if (blur > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), blur);
  cv::circle(image, {size.width / 3, size.height / 2}, size.width / 5 + 1, cv::Scalar(250), -1);
  cv::rectangle(image, {size.width / 2, size.height / 4}, {size.width - 2, size.height - 3}, cv::Scalar(10), -1);
  cv::line(image, {0, size.height - 1}, {size.width - 1, 0}, cv::Scalar(128), 2);
  return image;
}

void ExpectSameAsOpenCv(const cv::Mat& image, double low, double high, CannyScratch* scratch) {
  cv::Mat dx, dy;
  cv::Sobel(image, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(image, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Mat expected, edges;
  cv::Canny(dx, dy, expected, low, high, /*L2gradient=*/true);
  CannyFromDerivatives(dx, dy, low, high, scratch, &edges);
  ASSERT_EQ(edges.type(), CV_8UC1);
  ASSERT_EQ(edges.size(), image.size());
  EXPECT_EQ(cv::countNonZero(edges != expected), 0)
      << image.cols << "x" << image.rows << " thresholds " << low << "/" << high << ": "
      << cv::countNonZero(edges) << " edge pixels, OpenCV " << cv::countNonZero(expected);
}

TEST(CannyFromDerivatives, SameEdgePixelsAsOpenCv) {
  CannyScratch scratch;  // one scratch for every size: it must adapt
  int seed = 1;
  for (const cv::Size size : {cv::Size(640, 480), cv::Size(97, 61), cv::Size(3, 3), cv::Size(1, 1), cv::Size(1, 40),
                              cv::Size(33, 2)}) {
    for (const double blur : {0.0, 0.7, 2.0}) {
      const cv::Mat image = TestImage(size, seed++, blur);
      for (const auto& [low, high] : {std::pair{20.0, 50.0}, {0.0, 0.0}, {40.0, 40.0}, {5.0, 300.0}, {60.0, 20.0}}) {
        SCOPED_TRACE(::testing::Message() << "blur " << blur);
        ExpectSameAsOpenCv(image, low, high, &scratch);
      }
    }
  }
}

TEST(CannyFromDerivatives, UniformImageHasNoEdgeAndTheOutputBufferIsReused) {
  const cv::Mat flat(48, 64, CV_8UC1, cv::Scalar(77));
  cv::Mat dx, dy;
  cv::Sobel(flat, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(flat, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  CannyScratch scratch;
  cv::Mat edges(48, 64, CV_8UC1, cv::Scalar(255));
  const uchar* buffer = edges.data;
  CannyFromDerivatives(dx, dy, 20, 50, &scratch, &edges);
  EXPECT_EQ(edges.data, buffer);
  EXPECT_EQ(cv::countNonZero(edges), 0);
}

}  // namespace
}  // namespace ulysse
