#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core/persistence.hpp>

#include <fstream>
#include <string>
#include <unistd.h>

#include "core/base/error.h"
#include "core/io/sequence.h"
#include "tests/support/scratch_dir_test.h"

namespace ulysse {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class CameraIoTest : public testing::ScratchDirTest {
 protected:
  std::string LoadError(const std::string& text) {
    return ErrorOf("bad.yaml", text, [](const fs::path& p) { LoadCamera(p); });
  }
  std::string Where(int line) const { return ScratchDirTest::Where("bad.yaml", line); }
};

const char* kOpenCv = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 700., 0., 320.5, 0., 701.25, 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.1, 0.02, 0.001, -0.002, 0.003 ]
)";

// As written by ROS camera_calibration (no %YAML header, plain maps).
const char* kRos = R"(image_width: 1280
image_height: 720
camera_name: front
camera_matrix:
  rows: 3
  cols: 3
  data: [900.5, 0, 640.25, 0, 901, 360.75, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.05, -0.01, 0.0005, 0.0002, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [900.5, 0, 640.25, 0, 0, 901, 360.75, 0, 0, 0, 1, 0]
)";

TEST_F(CameraIoTest, ReadsOpenCvYaml) {
  const Camera c = LoadCamera(Write("camera.yaml", kOpenCv));
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.fx, 700);
  EXPECT_EQ(c.fy, 701.25);
  EXPECT_EQ(c.cx, 320.5);
  EXPECT_EQ(c.cy, 240);
  EXPECT_EQ(c.distortion, (std::array<double, 5>{-0.1, 0.02, 0.001, -0.002, 0.003}));
}

TEST_F(CameraIoTest, ReadsRosCameraInfo) {
  const Camera c = LoadCamera(Write("camera_info.yaml", kRos));
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  EXPECT_EQ(c.fx, 900.5);
  EXPECT_EQ(c.fy, 901);
  EXPECT_EQ(c.cx, 640.25);
  EXPECT_EQ(c.cy, 360.75);
  EXPECT_EQ(c.distortion, (std::array<double, 5>{0.05, -0.01, 0.0005, 0.0002, 0}));
}

TEST_F(CameraIoTest, ReadsFlowStyleRosAsInTheDocs) {
  const Camera c = LoadCamera(Write("flow.yaml",
      "image_width: 1280\nimage_height: 720\ncamera_name: front\n"
      "camera_matrix: {rows: 3, cols: 3, data: [900.5, 0, 640.25, 0, 901, 360.75, 0, 0, 1]}\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients: {rows: 1, cols: 5, data: [0.05, -0.01, 0.0005, 0.0002, 0]}\n"
      "rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}\n"
      "projection_matrix: {rows: 3, cols: 4, data: [900.5, 0, 640.25, 0, 0, 901, 360.75, 0, 0, 0, 1, 0]}\n"));
  EXPECT_EQ(c.fx, 900.5);
  EXPECT_EQ(c.cy, 360.75);
  EXPECT_EQ(c.distortion[0], 0.05);
}

TEST_F(CameraIoTest, SaveRoundTripsThroughOwnReaderAndOpenCv) {
  Camera c;
  c.width = 752;
  c.height = 480;
  c.fx = 458.654;
  c.fy = 457.296;
  c.cx = 367.215;
  c.cy = 248.375;
  c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0};
  const fs::path p = dir_ / "saved.yaml";
  SaveCamera(c, p);

  const Camera back = LoadCamera(p);
  EXPECT_EQ(back.width, c.width);
  EXPECT_EQ(back.height, c.height);
  EXPECT_EQ(back.fx, c.fx);  // bit-exact: the writer uses shortest round-trip text
  EXPECT_EQ(back.fy, c.fy);
  EXPECT_EQ(back.cx, c.cx);
  EXPECT_EQ(back.cy, c.cy);
  EXPECT_EQ(back.distortion, c.distortion);

  cv::FileStorage fs(p.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 752);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 480);
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  ASSERT_EQ(k.rows, 3);
  ASSERT_EQ(k.cols, 3);
  ASSERT_EQ(d.total(), 5u);
  EXPECT_EQ(k.at<double>(0, 0), c.fx);
  EXPECT_EQ(k.at<double>(1, 1), c.fy);
  EXPECT_EQ(k.at<double>(0, 2), c.cx);
  EXPECT_EQ(k.at<double>(1, 2), c.cy);
  EXPECT_EQ(k.at<double>(2, 2), 1.0);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(d.at<double>(i), c.distortion[i]) << i;
}

TEST_F(CameraIoTest, ReadsWhatOpenCvWrites) {
  const fs::path p = dir_ / "opencv.yaml";
  {
    cv::FileStorage fs(p.string(), cv::FileStorage::WRITE);
    fs << "image_width" << 320 << "image_height" << 240;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << 250, 0, 160.5, 0, 251, 120.25, 0, 0, 1);
    fs << "distortion_coefficients" << (cv::Mat_<double>(5, 1) << 0.1, -0.2, 0, 0, 0.05);
  }
  const Camera c = LoadCamera(p);
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.fx, 250);
  EXPECT_EQ(c.fy, 251);
  EXPECT_EQ(c.cx, 160.5);
  EXPECT_EQ(c.cy, 120.25);
  EXPECT_EQ(c.distortion, (std::array<double, 5>{0.1, -0.2, 0, 0, 0.05}));
}

TEST_F(CameraIoTest, DistortionCounts) {
  std::string four = kRos;
  four.replace(four.find("cols: 5\n  data: [0.05, -0.01, 0.0005, 0.0002, 0]"),
               std::string("cols: 5\n  data: [0.05, -0.01, 0.0005, 0.0002, 0]").size(),
               "cols: 4\n  data: [0.05, -0.01, 0.0005, 0.0002]");
  EXPECT_EQ(LoadCamera(Write("four.yaml", four)).distortion,
            (std::array<double, 5>{0.05, -0.01, 0.0005, 0.0002, 0}));

  std::string eight = kRos;
  eight.replace(eight.find("cols: 5\n  data: [0.05, -0.01, 0.0005, 0.0002, 0]"),
                std::string("cols: 5\n  data: [0.05, -0.01, 0.0005, 0.0002, 0]").size(),
                "cols: 8\n  data: [0.05, -0.01, 0.0005, 0.0002, 0.01, 0, 0, 0]");
  EXPECT_EQ(LoadCamera(Write("eight.yaml", eight)).distortion,
            (std::array<double, 5>{0.05, -0.01, 0.0005, 0.0002, 0.01}));

  std::string eight_rational = eight;
  eight_rational.replace(eight_rational.find("0.01, 0, 0, 0]"), 14, "0.01, 0.3, 0, 0]");
  const std::string e8 = LoadError(eight_rational);
  EXPECT_THAT(e8, HasSubstr(Where(9)));
  EXPECT_THAT(e8, HasSubstr("k4 = k5 = k6 = 0"));

  std::string three = kRos;
  three.replace(three.find("cols: 5\n  data: [0.05, -0.01, 0.0005, 0.0002, 0]"),
                std::string("cols: 5\n  data: [0.05, -0.01, 0.0005, 0.0002, 0]").size(),
                "cols: 3\n  data: [0.05, -0.01, 0.0005]");
  const std::string e3 = LoadError(three);
  EXPECT_THAT(e3, HasSubstr(Where(9)));
  EXPECT_THAT(e3, HasSubstr("must have 4 (k1 k2 p1 p2) or 5"));
  EXPECT_THAT(e3, HasSubstr("got 3"));
}

TEST_F(CameraIoTest, MissingDistortionIsPinhole) {
  const Camera c = LoadCamera(Write("pinhole.yaml",
                                    "image_width: 10\nimage_height: 10\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                                    "  data: [5, 0, 5, 0, 5, 5, 0, 0, 1]\n"));
  EXPECT_FALSE(c.HasDistortion());
}

TEST_F(CameraIoTest, MalformedFilesSayFileLineAndWhat) {
  std::string text = kOpenCv;
  // Missing key: reported at the map that lacks it (the first key, line 3).
  text.erase(text.find("camera_matrix"), text.find("distortion_coefficients") - text.find("camera_matrix"));
  std::string e = LoadError(text);
  EXPECT_THAT(e, HasSubstr(Where(3) + "missing key 'camera_matrix'"));

  text = kOpenCv;
  text.replace(text.find("image_height: 480"), 17, "image_height: tall");
  e = LoadError(text);
  EXPECT_THAT(e, HasSubstr(Where(4) + "'image_height' must be an integer, got 'tall'"));

  text = kOpenCv;
  text.replace(text.find("image_width: 640"), 16, "image_width: -640");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(3) + "image_width must be > 0"));

  text = kOpenCv;
  text.replace(text.find("[ 700.,"), 7, "[ -700.,");
  e = LoadError(text);
  EXPECT_THAT(e, HasSubstr(Where(5) + "invalid camera: fx"));

  text = kOpenCv;
  text.replace(text.find("0., 0., 1. ]"), 12, "0., 0., 1., 2. ]");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(9) + "'camera_matrix.data' must have 9 numbers, got 10"));

  text = kOpenCv;
  text.replace(text.find("rows: 3"), 7, "rows: 2");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(9) + "'camera_matrix.data' must have 6 numbers"));

  text = kOpenCv;
  text.replace(text.find("700., 0., 320.5"), 15, "700., 3., 320.5");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(5) + "camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1]"));

  text = kOpenCv;
  text.replace(text.find("-0.1,"), 5, ".nan,");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(14) + "'distortion_coefficients.data' must be finite"));

  text = kOpenCv;
  text.replace(text.find("data: [ -0.1"), 12, "data: { -0.1");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(14) + "invalid YAML"));

  text = kRos;
  text.replace(text.find("plumb_bob"), 9, "fisheye");
  EXPECT_THAT(LoadError(text), HasSubstr(Where(8) + "distortion_model must be plumb_bob"));

  EXPECT_THAT(LoadError("- 1\n- 2\n"), HasSubstr(Where(1) + "expected a camera"));
  EXPECT_THROW(LoadCamera(dir_ / "absent.yaml"), Error);
}

}  // namespace
}  // namespace ulysse
