#pragma once
// Big-endian integers in image headers (PNG chunks, JPEG segments).
#include <cstdint>

namespace ulysse::server {

inline uint32_t Be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}
inline uint16_t Be16(const unsigned char* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

}  // namespace ulysse::server
