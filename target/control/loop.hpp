// The control loop around Controller::tick(): the same tick in two clocks.
//
//   Stepped  — an external clock calls SteppedLoop::step(now_ns) once per period (the in-process
//              dry run between simulator physics steps, the tests). Deterministic.
//   Realtime — RealtimeLoop runs one thread at config.rate_hz: absolute-time clock_nanosleep on
//              CLOCK_MONOTONIC, optional SCHED_FIFO priority, mlockall and a prefaulted stack,
//              each with an `enforce` flag that makes start() fail with a clear message when the
//              setting cannot be had (libfranka's RealtimeConfig::kEnforce). A tick that starts
//              a whole period late skips the missed deadlines (counted) instead of bursting.
//              Optionally it holds a CPU wake-up latency request (PM QoS, /dev/cpu_dma_latency)
//              while it runs, so that idle CPUs do not sleep deeper than the loop can afford,
//              and puts its ticks at a fixed phase of CLOCK_MONOTONIC.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "target/control/controller.hpp"

namespace imp::config {
class Section;
}

namespace imp::control {

struct RealtimeConfig {
  bool sched_fifo = false;                         ///< run the control thread SCHED_FIFO
  std::int64_t priority = 80;                      ///< SCHED_FIFO priority 1..99
  bool enforce_sched_fifo = false;                 ///< fail start-up if SCHED_FIFO cannot be set
  bool lock_memory = false;                        ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  bool enforce_lock_memory = false;                ///< fail start-up if mlockall fails
  std::int64_t prefault_stack_bytes = 256 * 1024;  ///< stack touched before the loop (0: none)
  bool enforce_prefault = false;  ///< fail if the stack cannot be prefaulted (size too big)
  std::int64_t cpu = -1;          ///< pin the control thread to this CPU (-1: no pinning)
  /// Hold a PM QoS request for at most this CPU wake-up latency [µs] while the loop runs
  /// (/dev/cpu_dma_latency, as cyclictest does by default): idle states slower to leave are not
  /// entered. -1: no request.
  std::int64_t cpu_latency_us = -1;
  bool enforce_cpu_latency = false;  ///< fail start-up if the request cannot be made
  /// Where the ticks fall in the period: 0 ≤ phase < period [µs] puts every deadline at a
  /// multiple of the period on CLOCK_MONOTONIC plus this offset, so that other periodic work
  /// aligned the same way (a bus cycle, another real-time loop on the same CPU, cyclictest
  /// --secaligned) keeps a fixed distance from the tick instead of drifting into it. -1: the
  /// first deadline is one period after start, wherever that falls.
  std::int64_t phase_us = -1;
};

/// The first deadline of a loop started at `now_ns` [ns]: now + period when phase_ns < 0 (so
/// RealtimeConfig::phase_us × 1000 can be passed as it is), else the first instant after
/// `now_ns` at a multiple of the period plus phase_ns (0 ≤ phase < period).
[[nodiscard]] std::int64_t first_deadline_ns(std::int64_t now_ns, std::int64_t period_ns,
                                             std::int64_t phase_ns);

void bind(config::Section& section, RealtimeConfig& config);

/// What the real-time settings came out as (for the start-up report).
struct RealtimeReport {
  bool sched_fifo = false;
  int priority = 0;
  bool memory_locked = false;
  std::int64_t stack_prefaulted_bytes = 0;
  int cpu = -1;
  std::int64_t cpu_latency_us = -1;  ///< the CPU latency request held (-1: none)
  std::string notes;  ///< settings requested but not obtained (not enforced), and why
};

/// Stepped mode: one tick per call, driven by an external clock.
class SteppedLoop {
 public:
  explicit SteppedLoop(Controller& controller) : controller_(controller) {}
  /// First call starts the controller (enter motor mode). @note real-time safe
  Mode step(std::int64_t now_ns) {
    if (!started_) {
      controller_.start(now_ns);
      started_ = true;
    }
    return controller_.tick(now_ns);
  }
  void stop(std::int64_t now_ns) {
    if (started_) controller_.stop(now_ns);
    started_ = false;
  }

 private:
  Controller& controller_;
  bool started_ = false;
};

/// Real-time mode: the control thread.
class RealtimeLoop {
 public:
  RealtimeLoop(Controller& controller, const RealtimeConfig& config)
      : controller_(controller), config_(config) {}
  ~RealtimeLoop() { stop(); }
  RealtimeLoop(const RealtimeLoop&) = delete;
  RealtimeLoop& operator=(const RealtimeLoop&) = delete;

  /// Applies the settings (mlockall in the calling process; SCHED_FIFO, affinity and the stack
  /// prefault on the new thread) and starts ticking. Returns an empty string, or why an
  /// enforced setting failed (then no thread runs). Configuration time.
  [[nodiscard]] std::string start();
  /// Asks the thread to finish its tick, send the shutdown frames (Controller::stop) and exit;
  /// joins it. Safe to call twice and from a signal-driven main loop (not from a handler).
  void stop();

  [[nodiscard]] bool running() const { return running_.load(std::memory_order_acquire); }
  [[nodiscard]] const RealtimeReport& report() const { return report_; }
  /// Deadlines skipped because a tick started more than one period late.
  [[nodiscard]] std::uint64_t missed_deadlines() const {
    return missed_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t ticks() const { return ticks_.load(std::memory_order_relaxed); }

 private:
  void run(std::atomic<int>* setup_state);
  void release_cpu_latency();

  Controller& controller_;
  RealtimeConfig config_;
  RealtimeReport report_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> missed_{0};
  std::atomic<std::uint64_t> ticks_{0};
  std::string thread_error_;
  int cpu_latency_fd_ = -1;  ///< the open /dev/cpu_dma_latency that holds the request
};

}  // namespace imp::control
