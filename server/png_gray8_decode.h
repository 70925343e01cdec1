#pragma once
// The common frame, an 8-bit grayscale non-interlaced PNG, decoded without
// OpenCV: lodepng parses and unfilters, ISA-L inflates, ISA-L checks the chunk
// CRCs. On a 640x480 airlock frame this takes about half of cv::imdecode's time
// (libpng + zlib spend most of it inflating); see bench/image_decode.cc.
// The pixels are the same: PNG is lossless.
#include <string>

#include <opencv2/core.hpp>

namespace ulysse::server {

enum class PngGray8Decode {
  kDecoded,      // *gray holds the image
  kOtherFormat,  // a PNG, but not 8-bit gray non-interlaced: decode it another way
  kCorrupt,      // an 8-bit gray PNG that does not decode: *error says why
};

// `bytes` must start with the PNG signature and a complete IHDR chunk whose
// width and height the caller has already checked against its limits.
PngGray8Decode DecodePngGray8(const std::string& bytes, cv::Mat* gray, std::string* error);

}  // namespace ulysse::server
