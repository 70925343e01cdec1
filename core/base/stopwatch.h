#pragma once
// Wall-clock milliseconds since a steady-clock instant: the stage timers.
#include <chrono>

namespace ulysse {

using SteadyClock = std::chrono::steady_clock;

inline double MillisecondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

}  // namespace ulysse
