// Time on the control path: monotonic nanoseconds, absolute-time sleeping, and the clock
// interface that lets the same tick code run against the wall clock or a simulation's clock.
#pragma once

#include <cerrno>
#include <cstdint>
#include <ctime>

namespace imp::rt {

/// Nanoseconds since an arbitrary epoch (CLOCK_MONOTONIC). @note real-time safe
[[nodiscard]] inline std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

/// Sleeps until the absolute CLOCK_MONOTONIC time `deadline_ns` (clock_nanosleep TIMER_ABSTIME,
/// restarted after signals). A deadline before the clock's epoch (negative) lies in the past:
/// it returns at once, as for any past deadline, instead of retrying the call the kernel refuses.
/// @note real-time safe (the only blocking call of the control loop)
inline void sleep_until_ns(std::int64_t deadline_ns) {
  if (deadline_ns < 0) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000LL);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000LL;
inline constexpr std::int64_t kNsPerMs = 1'000'000LL;
inline constexpr std::int64_t kNsPerUs = 1'000LL;

[[nodiscard]] constexpr double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
[[nodiscard]] constexpr std::int64_t s_to_ns(double s) {
  return static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

}  // namespace imp::rt
