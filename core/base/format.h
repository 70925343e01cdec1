#pragma once
// printf-style text of up to four numbers: the figures in status reasons and
// overlays (every argument is a double; those the format does not name are
// ignored).
#include <cstdio>
#include <string>

namespace ulysse {

inline std::string Format(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[240];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

}  // namespace ulysse
