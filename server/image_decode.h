#pragma once
// Frame images to 8-bit gray: PNG or JPEG bytes (cv::imdecode, or for 8-bit
// gray PNG the faster DecodePngGray8, after reading the dimensions from the
// header so that a small file announcing a huge image is refused before any
// allocation), or raw GRAY8/RGB8 with their size.
// Never throws; on bad input returns false with *error naming the field.
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

#include "ulysse/v1/localizer.pb.h"

namespace ulysse::server {

struct ImageLimits {
  int max_width = 8192;
  int max_height = 8192;
  int64_t max_pixels = 33554432;  // 32 Mpx
};

// Width and height announced by a PNG or JPEG header; false when the bytes
// are neither or the header is truncated (*error says which).
bool PeekEncodedSize(const std::string& bytes, int* width, int* height, std::string* format,
                     std::string* error);

// `expected_width/height` > 0: the image must have this size (the session's camera).
bool DecodeImage(const v1::Image& image, const ImageLimits& limits, int expected_width,
                 int expected_height, cv::Mat* gray, std::string* error);

}  // namespace ulysse::server
