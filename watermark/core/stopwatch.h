// Wall-clock milliseconds for the reports (embedding, extraction, remeshing and evaluation times).
#pragma once

#include <chrono>

namespace hwm {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace hwm
