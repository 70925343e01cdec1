// Frame image decoding: PNG/JPEG/raw, sizes, limits and corrupt data.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "server/image_decode.h"

namespace ulysse::server {
namespace {

std::string Encode(const cv::Mat& image, const std::string& ext) {
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes));
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat Gradient(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) m.at<uint8_t>(y, x) = static_cast<uint8_t>((x * 3 + y) & 255);
  }
  return m;
}

TEST(PeekEncodedSize, ReadsPngAndJpegHeaders) {
  int w = 0, h = 0;
  std::string format, error;
  ASSERT_TRUE(PeekEncodedSize(Encode(Gradient(64, 48), ".png"), &w, &h, &format, &error)) << error;
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 48);
  EXPECT_EQ(format, "png");
  ASSERT_TRUE(PeekEncodedSize(Encode(Gradient(33, 17), ".jpg"), &w, &h, &format, &error)) << error;
  EXPECT_EQ(w, 33);
  EXPECT_EQ(h, 17);
  EXPECT_EQ(format, "jpeg");
  EXPECT_FALSE(PeekEncodedSize("GIF89a....", &w, &h, &format, &error));
  EXPECT_NE(error.find("neither PNG nor JPEG"), std::string::npos);
  EXPECT_FALSE(PeekEncodedSize(Encode(Gradient(8, 8), ".png").substr(0, 20), &w, &h, &format, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos);
}

TEST(DecodeImage, PngJpegAndRawGiveTheSameGray) {
  const cv::Mat gray = Gradient(40, 30);
  v1::Image png;
  png.set_encoded(Encode(gray, ".png"));
  cv::Mat out;
  std::string error;
  ASSERT_TRUE(DecodeImage(png, {}, 40, 30, &out, &error)) << error;
  EXPECT_EQ(cv::norm(out, gray, cv::NORM_INF), 0);

  v1::Image raw;
  raw.mutable_raw()->set_format(v1::PIXEL_FORMAT_GRAY8);
  raw.mutable_raw()->set_width(40);
  raw.mutable_raw()->set_height(30);
  raw.mutable_raw()->set_data(std::string(reinterpret_cast<const char*>(gray.data), 40 * 30));
  ASSERT_TRUE(DecodeImage(raw, {}, 40, 30, &out, &error)) << error;
  EXPECT_EQ(cv::norm(out, gray, cv::NORM_INF), 0);

  cv::Mat rgb;
  cv::cvtColor(gray, rgb, cv::COLOR_GRAY2RGB);
  v1::Image raw_rgb;
  raw_rgb.mutable_raw()->set_format(v1::PIXEL_FORMAT_RGB8);
  raw_rgb.mutable_raw()->set_width(40);
  raw_rgb.mutable_raw()->set_height(30);
  raw_rgb.mutable_raw()->set_data(std::string(reinterpret_cast<const char*>(rgb.data), 40 * 30 * 3));
  ASSERT_TRUE(DecodeImage(raw_rgb, {}, 40, 30, &out, &error)) << error;
  EXPECT_LE(cv::norm(out, gray, cv::NORM_INF), 1);

  v1::Image jpg;
  jpg.set_encoded(Encode(gray, ".jpg"));
  ASSERT_TRUE(DecodeImage(jpg, {}, 40, 30, &out, &error)) << error;
  EXPECT_EQ(out.size(), gray.size());
}

TEST(DecodeImage, RefusalsNameTheField) {
  const cv::Mat gray = Gradient(40, 30);
  struct Case {
    const char* name;
    v1::Image image;
    int expected_w, expected_h;
    const char* message;
  };
  std::vector<Case> cases;
  cases.push_back({"missing", v1::Image(), 40, 30, "frame.image: is required"});
  {
    v1::Image i;
    i.set_encoded("");
    cases.push_back({"empty", i, 40, 30, "frame.image.encoded: is empty"});
  }
  {
    v1::Image i;
    std::string png = Encode(gray, ".png");
    png.resize(png.size() / 2);  // truncated data, intact header
    i.set_encoded(png);
    cases.push_back({"truncated png", i, 40, 30, "frame.image.encoded: corrupt png"});
  }
  {
    v1::Image i;
    i.set_encoded(Encode(gray, ".png"));
    cases.push_back({"wrong size", i, 640, 480, "image is 40x30 but the session camera is 640x480"});
  }
  {
    v1::Image i;
    i.mutable_raw()->set_format(v1::PIXEL_FORMAT_GRAY8);
    i.mutable_raw()->set_width(40);
    i.mutable_raw()->set_height(30);
    i.mutable_raw()->set_data(std::string(100, 'x'));
    cases.push_back({"raw short", i, 40, 30, "frame.image.raw.data: has 100 bytes, expected"});
  }
  {
    v1::Image i;
    i.mutable_raw()->set_width(40);
    i.mutable_raw()->set_height(30);
    cases.push_back({"raw no format", i, 40, 30, "frame.image.raw.format: must be GRAY8 or RGB8"});
  }
  {
    v1::Image i;
    i.mutable_raw()->set_format(v1::PIXEL_FORMAT_GRAY8);
    i.mutable_raw()->set_width(-4);
    i.mutable_raw()->set_height(30);
    cases.push_back({"raw negative", i, 0, 0, "frame.image.raw: width and height must be > 0"});
  }
  {
    v1::Image i;
    i.mutable_raw()->set_format(v1::PIXEL_FORMAT_GRAY8);
    i.mutable_raw()->set_width(100000);
    i.mutable_raw()->set_height(100000);
    cases.push_back({"raw huge", i, 0, 0, "exceeds the limit"});
  }
  {
    // A PNG header announcing 60000x60000 pixels: refused before decoding.
    std::string png = Encode(gray, ".png");
    const unsigned char big[8] = {0, 0, 0xea, 0x60, 0, 0, 0xea, 0x60};
    png.replace(16, 8, reinterpret_cast<const char*>(big), 8);
    v1::Image i;
    i.set_encoded(png);
    cases.push_back({"png bomb", i, 0, 0, "60000x60000 exceeds the limit"});
  }
  for (const Case& c : cases) {
    cv::Mat out;
    std::string error;
    EXPECT_FALSE(DecodeImage(c.image, {}, c.expected_w, c.expected_h, &out, &error)) << c.name;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.name << ": " << error;
  }
}

}  // namespace
}  // namespace ulysse::server
