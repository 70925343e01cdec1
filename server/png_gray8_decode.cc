#include "server/png_gray8_decode.h"

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <memory>

#include <isa-l/crc.h>
#include <isa-l/igzip_lib.h>
#include <lodepng.h>

#include "server/big_endian.h"

namespace ulysse::server {
namespace {

// What the inflate callback needs to know: lodepng does not pass the size it expects.
struct InflateTarget {
  size_t scanline_bytes = 0;  // height * (1 filter byte + width)
};

// lodepng's custom_zlib hook: the whole zlib stream of the IDAT chunks, inflated by
// ISA-L into exactly the scanline bytes the header announces (its adler32 checked).
unsigned InflateWithIsal(unsigned char** out, size_t* out_size, const unsigned char* in,
                         size_t in_size, const LodePNGDecompressSettings* settings) {
  const auto* target = static_cast<const InflateTarget*>(settings->custom_context);
  if (in_size > UINT32_MAX || target->scanline_bytes > UINT32_MAX) return 1;
  // The state holds ISA-L's tables (tens of KB): one per worker thread, reset per image.
  thread_local std::unique_ptr<inflate_state> state = std::make_unique<inflate_state>();
  isal_inflate_init(state.get());
  state->crc_flag = ISAL_ZLIB;
  state->next_in = const_cast<uint8_t*>(in);
  state->avail_in = static_cast<uint32_t>(in_size);
  auto* buffer = static_cast<unsigned char*>(std::malloc(target->scanline_bytes));  // lodepng frees it
  if (!buffer) return 1;
  state->next_out = buffer;
  state->avail_out = static_cast<uint32_t>(target->scanline_bytes);
  if (isal_inflate_stateless(state.get()) != ISAL_DECOMP_OK ||
      state->total_out != target->scanline_bytes) {
    std::free(buffer);
    return 1;
  }
  *out = buffer;
  *out_size = target->scanline_bytes;
  return 0;
}

// lodepng's own CRC is bytewise (a third of its decoding time): ISA-L checks
// every chunk instead and lodepng is told to skip it.
bool ChunksAreIntact(const unsigned char* p, size_t n, std::string* error) {
  size_t at = 8;
  while (at + 12 <= n) {
    const uint32_t length = Be32(p + at);
    if (length > n - at - 12) {
      *error = "chunk at byte " + std::to_string(at) + " runs past the end of the data";
      return false;
    }
    const uint32_t stored = Be32(p + at + 8 + length);
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
    const bool fuzzing = true;  // lets mutated data reach the inflater and lodepng
#else
    const bool fuzzing = false;
#endif
    if (!fuzzing && crc32_gzip_refl(0, p + at + 4, uint64_t{length} + 4) != stored) {
      std::string name(reinterpret_cast<const char*>(p + at + 4), 4);
      for (char& c : name) c = std::isalpha(static_cast<unsigned char>(c)) ? c : '?';  // damaged data stays printable
      *error = "chunk '" + name + "' at byte " + std::to_string(at) + " has a bad CRC";
      return false;
    }
    if (std::memcmp(p + at + 4, "IEND", 4) == 0) return true;
    at += 12 + length;
  }
  *error = "no IEND chunk (truncated data)";
  return false;
}

}  // namespace

PngGray8Decode DecodePngGray8(const std::string& bytes, cv::Mat* gray, std::string* error) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  // IHDR data starts at byte 16: width(4) height(4) depth(1) color(1) compression(1) filter(1) interlace(1).
  if (n < 33) return PngGray8Decode::kOtherFormat;
  const uint32_t width = Be32(p + 16), height = Be32(p + 20);
  const bool gray8 = p[24] == 8 && p[25] == 0 && p[28] == 0;
  if (!gray8 || width == 0 || height == 0 || width > INT32_MAX || height > INT32_MAX) {
    return PngGray8Decode::kOtherFormat;
  }
  if (!ChunksAreIntact(p, n, error)) return PngGray8Decode::kCorrupt;

  InflateTarget target;
  target.scanline_bytes = size_t{height} * (size_t{width} + 1);
  LodePNGState state;
  lodepng_state_init(&state);
  state.info_raw.colortype = LCT_GREY;  // as stored: lodepng hands over its unfiltered buffer
  state.info_raw.bitdepth = 8;
  state.decoder.ignore_crc = 1;
  state.decoder.zlibsettings.custom_zlib = InflateWithIsal;
  state.decoder.zlibsettings.custom_context = &target;
  unsigned char* pixels = nullptr;
  unsigned w = 0, h = 0;
  const unsigned code = lodepng_decode(&pixels, &w, &h, &state, p, n);
  lodepng_state_cleanup(&state);
  std::unique_ptr<unsigned char, decltype(&std::free)> owned(pixels, &std::free);
  if (code != 0) {
    // 110: the custom inflate failed, lodepng's text for it names no cause.
    *error = code == 110 ? std::string("the compressed image data does not inflate (zlib stream or adler32 is bad)")
                         : std::string(lodepng_error_text(code));
    return PngGray8Decode::kCorrupt;
  }
  if (w != width || h != height || !pixels) {
    *error = "decoded size differs from the header";
    return PngGray8Decode::kCorrupt;
  }
  cv::Mat image(static_cast<int>(h), static_cast<int>(w), CV_8UC1);
  std::memcpy(image.data, pixels, size_t{w} * h);
  *gray = image;
  return PngGray8Decode::kDecoded;
}

}  // namespace ulysse::server
