// Milliseconds of wall-clock time, as the detectors' and the renderer's stage timings report
// them (steps_ms, time_ms, build_ms).
#pragma once

#include <chrono>

namespace ringsim {

// Steady-clock milliseconds since `start`.
inline double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace ringsim
