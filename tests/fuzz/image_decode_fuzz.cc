// libFuzzer: frame image decoding (PNG/JPEG header peek, the 8-bit gray PNG
// fast path, cv::imdecode, raw images). Must return true or false with a message; never crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "server/image_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  ulysse::server::ImageLimits limits;
  limits.max_width = 1024;
  limits.max_height = 1024;
  limits.max_pixels = 1 << 20;
  ulysse::v1::Image image;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] & 1) {
    // Raw: the next 4 bytes give width and height (16 bits each).
    if (bytes.size() < 4) return 0;
    auto* raw = image.mutable_raw();
    raw->set_format(static_cast<ulysse::v1::PixelFormat>((data[0] >> 1) % 4));
    raw->set_width((static_cast<uint8_t>(bytes[0]) << 8) | static_cast<uint8_t>(bytes[1]));
    raw->set_height((static_cast<uint8_t>(bytes[2]) << 8) | static_cast<uint8_t>(bytes[3]));
    raw->set_data(bytes.substr(4));
  } else {
    image.set_encoded(bytes);
  }
  cv::Mat gray;
  std::string error;
  const bool ok = ulysse::server::DecodeImage(image, limits, 0, 0, &gray, &error);
  if (ok && (gray.empty() || gray.type() != CV_8UC1)) __builtin_trap();
  if (!ok && error.empty()) __builtin_trap();
  return 0;
}
