// The 8-bit gray PNG fast path: the same pixels as the encoder was given, on
// every PNG row filter and compression level, the other PNG kinds handed back
// to OpenCV, and damaged data refused with what was wrong.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include <lodepng.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "server/image_decode.h"
#include "server/png_gray8_decode.h"

namespace ulysse::server {
namespace {

// Noise over a gradient: every filter type gets used and the data does not
// compress to nothing.
cv::Mat Scene(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> noise(-12, 12);
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      m.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>((x * 7 + y * 3) % 200 + 20 + noise(rng));
    }
  }
  return m;
}

std::string EncodeWithLodepng(const cv::Mat& gray, LodePNGFilterStrategy filter, bool stored = false) {
  LodePNGState state;
  lodepng_state_init(&state);
  state.info_raw.colortype = LCT_GREY;
  state.info_raw.bitdepth = 8;
  state.info_png.color.colortype = LCT_GREY;
  state.info_png.color.bitdepth = 8;
  state.encoder.auto_convert = 0;
  state.encoder.filter_strategy = filter;
  if (stored) state.encoder.zlibsettings.btype = 0;  // deflate's uncompressed blocks
  unsigned char* png = nullptr;
  size_t size = 0;
  const unsigned code = lodepng_encode(&png, &size, gray.data, gray.cols, gray.rows, &state);
  lodepng_state_cleanup(&state);
  EXPECT_EQ(code, 0u) << lodepng_error_text(code);
  std::string bytes(reinterpret_cast<const char*>(png), size);
  std::free(png);
  return bytes;
}

std::string EncodeWithOpenCv(const cv::Mat& image, std::vector<int> params = {}) {
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(".png", image, bytes, params));
  return std::string(bytes.begin(), bytes.end());
}

uint32_t Crc(const std::string& bytes, size_t from, size_t length);

TEST(DecodePngGray8, GivesBackThePixelsForEveryRowFilter) {
  // Filter types none, sub, up, average, paeth, then lodepng's adaptive choice.
  const LodePNGFilterStrategy filters[] = {LFS_ZERO, LFS_ONE, LFS_TWO, LFS_THREE, LFS_FOUR, LFS_MINSUM};
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(41, 30), cv::Size(640, 480)}) {
    const cv::Mat gray = Scene(size.width, size.height, 7);
    for (LodePNGFilterStrategy filter : filters) {
      cv::Mat out;
      std::string error;
      ASSERT_EQ(DecodePngGray8(EncodeWithLodepng(gray, filter), &out, &error), PngGray8Decode::kDecoded)
          << size << " filter " << filter << ": " << error;
      ASSERT_EQ(out.type(), CV_8UC1);
      ASSERT_EQ(out.size(), gray.size());
      EXPECT_EQ(cv::norm(out, gray, cv::NORM_INF), 0) << size << " filter " << filter;
    }
  }
}

TEST(DecodePngGray8, AgreesWithOpenCvOnItsOwnFilesAtEveryLevel) {
  const cv::Mat gray = Scene(320, 240, 11);
  for (int level = 0; level <= 9; ++level) {
    const std::string png = EncodeWithOpenCv(gray, {cv::IMWRITE_PNG_COMPRESSION, level});
    cv::Mat out;
    std::string error;
    ASSERT_EQ(DecodePngGray8(png, &out, &error), PngGray8Decode::kDecoded) << "level " << level << ": " << error;
    const cv::Mat reference =
        cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<char*>(png.data())),
                     cv::IMREAD_GRAYSCALE);
    EXPECT_EQ(cv::norm(out, reference, cv::NORM_INF), 0) << "level " << level;
  }
}

TEST(DecodePngGray8, OtherKindsOfPngAreLeftToOpenCv) {
  const cv::Mat gray = Scene(40, 30, 3);
  cv::Mat rgb, gray16;
  cv::cvtColor(gray, rgb, cv::COLOR_GRAY2BGR);
  gray.convertTo(gray16, CV_16UC1, 256.0);
  for (const auto& [name, image] : {std::pair<const char*, cv::Mat>{"rgb", rgb}, {"16-bit", gray16}}) {
    const std::string png = EncodeWithOpenCv(image);
    cv::Mat out;
    std::string error;
    EXPECT_EQ(DecodePngGray8(png, &out, &error), PngGray8Decode::kOtherFormat) << name;
    // DecodeImage still turns them into the same gray image.
    v1::Image frame;
    frame.set_encoded(png);
    ASSERT_TRUE(DecodeImage(frame, {}, 40, 30, &out, &error)) << name << ": " << error;
    EXPECT_LE(cv::norm(out, gray, cv::NORM_INF), 1) << name;
  }
}

// Byte offset of the first IDAT chunk's length field.
size_t FirstIdat(const std::string& png) {
  const size_t at = png.find("IDAT");
  EXPECT_NE(at, std::string::npos);
  return at - 4;
}

void StoreBe32(std::string* bytes, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) (*bytes)[at + i] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
}

uint32_t Be32At(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

TEST(DecodePngGray8, DamagedDataIsRefusedWithTheCause) {
  const std::string good = EncodeWithLodepng(Scene(64, 48, 5), LFS_MINSUM);
  const size_t idat = FirstIdat(good);
  const uint32_t idat_length = Be32At(good, idat);
  struct Case {
    const char* name;
    std::string png;
    const char* message;
  };
  std::vector<Case> cases;
  {
    std::string png = good;
    png[idat + 8 + idat_length / 2] ^= 0x55;  // a flipped byte in the pixels
    cases.push_back({"bad crc", png, "chunk 'IDAT' at byte"});
  }
  {
    // The same flipped byte with its chunk CRC made to match: only zlib's own
    // checks (stream structure, adler32) can tell.
    std::string png = good;
    png[idat + 8 + idat_length / 2] ^= 0x55;
    StoreBe32(&png, idat + 8 + idat_length, Crc(png, idat + 4, idat_length + 4));
    cases.push_back({"bad zlib data", png, "does not inflate"});
  }
  {
    // In deflate's uncompressed blocks a flipped byte leaves a valid stream:
    // only the adler32 of the inflated data can tell.
    std::string png = EncodeWithLodepng(Scene(64, 48, 5), LFS_ZERO, /*stored=*/true);
    const size_t at = FirstIdat(png);
    const uint32_t length = Be32At(png, at);
    png[at + 8 + length / 2] ^= 0x55;
    StoreBe32(&png, at + 8 + length, Crc(png, at + 4, length + 4));
    cases.push_back({"bad adler32", png, "does not inflate"});
  }
  cases.push_back({"truncated", good.substr(0, idat + 8 + idat_length / 2), "runs past the end"});
  cases.push_back({"no IEND", good.substr(0, good.size() - 12), "no IEND chunk"});
  {
    std::string png = good;
    StoreBe32(&png, 16, 65);  // the header says one column more than the data holds
    StoreBe32(&png, 29, Crc(png, 12, 17));
    cases.push_back({"wrong width", png, "does not inflate"});
  }
  for (const Case& c : cases) {
    cv::Mat out;
    std::string error;
    EXPECT_EQ(DecodePngGray8(c.png, &out, &error), PngGray8Decode::kCorrupt) << c.name;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.name << ": " << error;
    // Through DecodeImage: the field named, INVALID_ARGUMENT's message.
    v1::Image frame;
    frame.set_encoded(c.png);
    EXPECT_FALSE(DecodeImage(frame, {}, 0, 0, &out, &error)) << c.name;
    EXPECT_NE(error.find("frame.image.encoded: corrupt png ("), std::string::npos) << c.name << ": " << error;
  }
}

// PNG's CRC-32 (the zlib/gzip one), here via lodepng so that the test does not
// check the decoder's CRC with the decoder's own CRC code.
uint32_t Crc(const std::string& bytes, size_t from, size_t length) {
  return lodepng_crc32(reinterpret_cast<const unsigned char*>(bytes.data()) + from, length);
}

}  // namespace
}  // namespace ulysse::server
