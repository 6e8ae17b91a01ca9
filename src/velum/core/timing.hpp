#pragma once
// Wall-clock helpers shared by the stages (timings in results, time limits).
#include <chrono>

namespace velum {

using Clock = std::chrono::steady_clock;

/// Seconds elapsed since t0 on the steady clock.
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace velum
