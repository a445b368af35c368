// Time stamps: every sample carries a steady-clock time stamp taken when it arrived.
#pragma once

#include <chrono>

namespace fog {

using Clock = std::chrono::steady_clock;
using Time = Clock::time_point;
using Duration = Clock::duration;

inline Time now() { return Clock::now(); }
inline double to_seconds(Duration d) { return std::chrono::duration<double>(d).count(); }
inline Duration from_seconds(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}
// Seconds since the clock's epoch (for logs and recordings, where a plain number is needed).
inline double seconds_since_epoch(Time t) { return to_seconds(t.time_since_epoch()); }
inline Time time_from_seconds(double s) { return Time(from_seconds(s)); }

}  // namespace fog
