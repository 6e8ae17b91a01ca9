#pragma once
// Wall-clock helpers shared by the stages (timings in results, time limits).
#include <chrono>

namespace velum {

using Clock = std::chrono::steady_clock;

/// Seconds elapsed since t0 on the steady clock.
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// A throttle for progress reports from a tight loop: due() is true once
/// per `seconds` of wall clock (the first time after `seconds`).
class Every {
public:
  explicit Every(double seconds) : seconds_(seconds) {}
  bool due() {
    if (seconds_since(last_) < seconds_) return false;
    last_ = Clock::now();
    return true;
  }

  /// When due: progress(stage, the share of limit_s elapsed since t0 (-1
  /// without a limit), message()). The message is built only then; progress
  /// may be empty (no report) and may throw (the command line's Ctrl-C).
  template <class Progress, class Message>
  void report(const Progress& progress, const char* stage, Clock::time_point t0, double limit_s,
              const Message& message) {
    if (!progress || !due()) return;
    progress(stage, limit_s > 0 ? seconds_since(t0) / limit_s : -1, message());
  }

private:
  double seconds_;
  Clock::time_point last_ = Clock::now();
};

}  // namespace velum
