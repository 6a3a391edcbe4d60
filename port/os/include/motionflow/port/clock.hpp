// The controller's clocks (POSIX): CLOCK_MONOTONIC for timers and cycle times, CLOCK_REALTIME
// for message stamps and staleness.
//
// Cost: one clock_gettime each (served by the vDSO on Linux x86-64, aarch64 and armhf: no
// system call); no allocation; thread-safe. Clock is the interface the controller takes (tests
// plug in a manual clock); SystemClock reads the two POSIX clocks.
#pragma once

#include <cmath>
#include <cstdint>

namespace mf::port {

constexpr double kNsPerS = 1e9;
/// A span in seconds as nanoseconds, rounded to the nearest (the timers' unit). Saturates at
/// +-9.2e18 ns (292 years) instead of overflowing; NaN gives 0.
inline std::int64_t ns_from_s(double s) noexcept {
  const double ns = s * kNsPerS;
  if (!(ns == ns)) return 0;
  if (ns >= 9.2e18) return INT64_MAX;
  if (ns <= -9.2e18) return INT64_MIN;
  return static_cast<std::int64_t>(std::llround(ns));
}

/// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns() noexcept;
/// CLOCK_REALTIME in seconds since the epoch.
double realtime_s() noexcept;

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t mono_ns() noexcept = 0;  ///< CLOCK_MONOTONIC: timers, cycle times
  virtual double wall_s() noexcept = 0;         ///< CLOCK_REALTIME: stamps, staleness
};

class SystemClock final : public Clock {
 public:
  std::int64_t mono_ns() noexcept override { return monotonic_ns(); }
  double wall_s() noexcept override { return realtime_s(); }
};

}  // namespace mf::port
