#include "server/image_decode.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "server/big_endian.h"
#include "server/png_gray8_decode.h"

namespace ulysse::server {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

bool CheckSize(int w, int h, const ImageLimits& limits, int expected_w, int expected_h,
               const std::string& field, std::string* error) {
  if (w <= 0 || h <= 0) {
    return Fail(error, field + ": width and height must be > 0, got " + std::to_string(w) + "x" +
                           std::to_string(h));
  }
  if (w > limits.max_width || h > limits.max_height ||
      static_cast<int64_t>(w) * h > limits.max_pixels) {
    return Fail(error, field + ": " + std::to_string(w) + "x" + std::to_string(h) +
                           " exceeds the limit of " + std::to_string(limits.max_width) + "x" +
                           std::to_string(limits.max_height) + " (" +
                           std::to_string(limits.max_pixels) + " pixels)");
  }
  if (expected_w > 0 && expected_h > 0 && (w != expected_w || h != expected_h)) {
    return Fail(error, field + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                           " but the session camera is " + std::to_string(expected_w) + "x" +
                           std::to_string(expected_h));
  }
  return true;
}

}  // namespace

bool PeekEncodedSize(const std::string& bytes, int* width, int* height, std::string* format,
                     std::string* error) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 8 && std::equal(kPng, kPng + 8, p)) {
    // The IHDR chunk comes first: length(4) "IHDR" width(4) height(4).
    if (n < 24 || std::string(bytes.data() + 12, 4) != "IHDR") {
      return Fail(error, "PNG header is truncated (no IHDR chunk)");
    }
    const uint32_t w = Be32(p + 16), h = Be32(p + 20);
    if (w > 0x7fffffff || h > 0x7fffffff) return Fail(error, "PNG dimensions are out of range");
    *width = static_cast<int>(w);
    *height = static_cast<int>(h);
    *format = "png";
    return true;
  }
  if (n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff) {
    // Walk the markers up to a start-of-frame (SOF0..SOF15 except DHT, JPG, DAC).
    size_t i = 2;
    while (i + 4 <= n) {
      if (p[i] != 0xff) return Fail(error, "JPEG marker expected at byte " + std::to_string(i));
      const unsigned char marker = p[i + 1];
      if (marker == 0xff) {  // fill byte
        ++i;
        continue;
      }
      if (marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) {
        i += 2;
        continue;
      }
      const uint16_t length = Be16(p + i + 2);
      if (length < 2) return Fail(error, "JPEG segment length is invalid");
      const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 &&
                       marker != 0xcc;
      if (sof) {
        if (i + 9 > n) return Fail(error, "JPEG header is truncated in the frame header");
        *height = Be16(p + i + 5);
        *width = Be16(p + i + 7);
        *format = "jpeg";
        return true;
      }
      if (marker == 0xd9 || marker == 0xda) break;  // end of image / scan before any frame
      i += 2 + length;
    }
    return Fail(error, "JPEG header is truncated (no frame header)");
  }
  return Fail(error, "neither PNG nor JPEG (unknown signature)");
}

bool DecodeImage(const v1::Image& image, const ImageLimits& limits, int expected_width,
                 int expected_height, cv::Mat* gray, std::string* error) {
  switch (image.data_case()) {
    case v1::Image::DATA_NOT_SET: return Fail(error, "frame.image: is required (encoded or raw)");
    case v1::Image::kEncoded: {
      const std::string& bytes = image.encoded();
      if (bytes.empty()) return Fail(error, "frame.image.encoded: is empty");
      int w = 0, h = 0;
      std::string format, why;
      if (!PeekEncodedSize(bytes, &w, &h, &format, &why)) {
        return Fail(error, "frame.image.encoded: " + why);
      }
      if (!CheckSize(w, h, limits, expected_width, expected_height, "frame.image.encoded", error)) {
        return false;
      }
      if (format == "png") {
        switch (DecodePngGray8(bytes, gray, &why)) {
          case PngGray8Decode::kDecoded: return true;
          case PngGray8Decode::kCorrupt: return Fail(error, "frame.image.encoded: corrupt png (" + why + ")");
          case PngGray8Decode::kOtherFormat: break;  // colour, 16-bit, interlaced: OpenCV below
        }
      }
      cv::Mat decoded;
      try {
        const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                             const_cast<char*>(bytes.data()));
        decoded = cv::imdecode(buffer, cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception& e) {
        return Fail(error, "frame.image.encoded: corrupt " + format + " (" + e.what() + ")");
      }
      if (decoded.empty()) return Fail(error, "frame.image.encoded: corrupt " + format + " (cannot decode)");
      if (decoded.cols != w || decoded.rows != h) {
        return Fail(error, "frame.image.encoded: decoded size differs from the header");
      }
      *gray = decoded;
      return true;
    }
    case v1::Image::kRaw: {
      const v1::RawImage& raw = image.raw();
      int channels = 0;
      switch (raw.format()) {
        case v1::PIXEL_FORMAT_GRAY8: channels = 1; break;
        case v1::PIXEL_FORMAT_RGB8: channels = 3; break;
        default:
          return Fail(error, "frame.image.raw.format: must be GRAY8 or RGB8, got " +
                                 std::to_string(raw.format()));
      }
      if (!CheckSize(raw.width(), raw.height(), limits, expected_width, expected_height,
                     "frame.image.raw", error)) {
        return false;
      }
      const int64_t expected = static_cast<int64_t>(raw.width()) * raw.height() * channels;
      if (static_cast<int64_t>(raw.data().size()) != expected) {
        return Fail(error, "frame.image.raw.data: has " + std::to_string(raw.data().size()) +
                               " bytes, expected width*height*" + std::to_string(channels) + " = " +
                               std::to_string(expected));
      }
      const cv::Mat view(raw.height(), raw.width(), channels == 1 ? CV_8UC1 : CV_8UC3,
                         const_cast<char*>(raw.data().data()));
      if (channels == 1) {
        *gray = view.clone();
      } else {
        cv::cvtColor(view, *gray, cv::COLOR_RGB2GRAY);
      }
      return true;
    }
  }
  return Fail(error, "frame.image: unknown kind");
}

}  // namespace ulysse::server
