// Wall-clock milliseconds for the timings the commands print (never for test assertions).
#pragma once

#include <chrono>

namespace envlight {

using Clock = std::chrono::steady_clock;

inline double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace envlight
