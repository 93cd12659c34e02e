// `imp latency`: wake-up latency of a 200 Hz SCHED_FIFO clock_nanosleep loop beside
// cyclictest (rt-tests) at the same period and priority, run at the same time (docs/latency.md).
//
// Wake-up latency = the time the loop thread runs again after clock_nanosleep(TIMER_ABSTIME)
// minus the deadline it asked for (what cyclictest measures). The loop measured is, by default,
// the target's own RealtimeLoop around a real Controller::tick() (run_target_loop(),
// target_loop_latency.hpp), or with LoopKind::kReference run_reference_loop(): the same tick
// discipline (absolute-time CLOCK_MONOTONIC sleeps, SCHED_FIFO, mlockall, prefaulted stack,
// preallocated sample buffer) with a fixed stand-in compute per tick. Outputs name the loop.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tools/report/json.hpp"

namespace imp::eval {

/// kProcesses: imp-target as its own process in the three-process run (imp sim, imp host,
/// imp-target over DDS), measured from its telemetry; kSim: imp-target as its own process with
/// imp sim alone in another (its actuators on the CAN socket, no host: the controller waits for a
/// patch). For both the caller supplies the runner (LatencyOptions::external_loop).
enum class LoopKind { kTarget, kReference, kProcesses, kSim };

struct LatencyOptions {
  LoopKind loop = LoopKind::kTarget;
  std::string urdf;                 ///< target loop: the arm model (empty: the source tree's)
  double seconds = 10.0;            ///< run length of both measurements [s], 1..3600
  int priority = 80;                ///< SCHED_FIFO priority, 1..99, the same for both
  std::int64_t period_us = 5000;    ///< 5 ms = 200 Hz
  std::int64_t work_us = 20;        ///< reference loop: stand-in compute per tick [µs]
  int cpu = -1;                     ///< pin both to this CPU (-1: no pinning)
  /// The loop's ticks fall this long after cyclictest's [µs], 0 ≤ phase < period, so that on
  /// one CPU at one priority neither ever waits for the other to finish. Both are aligned to
  /// CLOCK_MONOTONIC (cyclictest --secaligned, RealtimeConfig::phase_us) at phases mirror images
  /// of each other about 0: cyclictest at (period − phase)/2, the loop as far the other side,
  /// so that both keep the same distances to anything aligned to whole milliseconds (the
  /// kernel's tick). -1: neither aligned (their distance is whatever the start-up left).
  /// `imp latency` defaults it to default_phase_us().
  std::int64_t phase_us = 2500;
  std::string cyclictest = "cyclictest";
  std::string out_dir;              ///< histograms (CSV, PNG) and results.json; empty: none
  std::int64_t histogram_max_us = 20000;  ///< latencies above are counted as overflows
  /// Runs the loop measured when loop == kProcesses or kSim (while cyclictest runs).
  std::function<struct LoopResult(const LatencyOptions&)> external_loop;
  /// Set by run_latency for every loop: cyclictest's run on CLOCK_MONOTONIC [ns]. The
  /// in-process loops tick inside it; an external loop runs longer (its processes start after
  /// cyclictest and stop after it) and counts only its ticks inside, so that both are measured
  /// over the same time: with cyclictest gone the machine is another (docs/latency.md).
  std::int64_t window_start_ns = 0;
  std::int64_t window_end_ns = 0;
  /// Set by run_latency for every loop: its phase on CLOCK_MONOTONIC [µs] (-1: not aligned).
  std::int64_t loop_phase_us = -1;
};

/// Percentiles of a latency distribution [µs].
struct LatencyStats {
  std::uint64_t count = 0;
  double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0, mean_us = 0, min_us = 0;
  std::uint64_t overflows = 0;        ///< samples above the histogram range
  std::vector<std::uint64_t> histogram;  ///< 1 µs buckets from 0
};

/// Percentiles from a histogram of 1 µs buckets (overflows count as `max_us`).
[[nodiscard]] LatencyStats stats_from_histogram(std::vector<std::uint64_t> histogram,
                                                std::uint64_t overflows, double max_us,
                                                double min_us, double mean_us);
/// Percentiles from raw samples [ns] (nearest-rank on the sorted samples; the histogram is
/// filled too, up to `histogram_max_us`).
[[nodiscard]] LatencyStats stats_from_samples_ns(std::vector<std::int64_t> samples_ns,
                                                 std::int64_t histogram_max_us);

/// The distance between the loop's ticks and cyclictest's [µs] that treats both alike beside a
/// camera of `camera_rate_hz` (0: no camera): the largest multiple of the greatest common
/// divisor of the period and the frame period not above half the period. A loop's ticks fall
/// on the camera's frame cycle only at multiples of that divisor (1667 µs for 200 Hz beside
/// 30 Hz: 20 phases per 100 ms), so two loops that far apart meet every phase of the cycle
/// equally often, and a load that follows the frames (rendering, the frames' transport, the
/// host's receive) weighs on both alike, wherever a run's start put it. Half the period
/// without a camera, or when no such multiple exists (a frame period that is a whole number
/// of loop periods).
[[nodiscard]] std::int64_t default_phase_us(std::int64_t period_us, double camera_rate_hz);

/// Throws std::invalid_argument naming the option when one is out of range (run_latency and
/// run_reference_loop call it too).
void validate_latency_options(const LatencyOptions& options);

/// Can this process run a SCHED_FIFO thread at `priority`? Empty string when yes, else why
/// not and how to grant it.
[[nodiscard]] std::string check_realtime_privileges(int priority);

struct LoopResult {
  std::string label;  ///< "reference loop (target tick discipline, stand-in compute)"
  LatencyStats wake;
  LatencyStats compute;
  std::uint64_t missed_deadlines = 0;  ///< ticks that started more than a period late
  std::string notes;                   ///< settings not obtained (mlockall …)
  /// kProcesses: camera capture → the first tick that used the snapshot [µs].
  std::optional<LatencyStats> capture_to_use;
  /// kProcesses: where capture → use went, as the simulator and the host print it (rendering
  /// and serialising; the frame's age when the host took it; the host's own stage times).
  std::string chain;
};
/// Runs the reference loop for options.seconds. Throws std::runtime_error when SCHED_FIFO
/// cannot be set.
[[nodiscard]] LoopResult run_reference_loop(const LatencyOptions& options);

/// Parses cyclictest's --histfile output ("%06d %06d" rows, "# Max Latencies:" …).
/// Throws std::runtime_error when it has no histogram.
[[nodiscard]] LatencyStats parse_cyclictest_histogram(const std::string& text);

struct LatencyRun {
  LoopResult loop;
  LatencyStats cyclictest;
  bool cyclictest_ran = false;
  std::string cyclictest_problem;
  double p99_ratio = 0.0;  ///< loop p99 / cyclictest p99 (0 when cyclictest did not run)
  std::vector<std::string> files;
  std::string plot_message;
};
/// Checks privileges and cyclictest, runs both at the same time, writes the outputs.
/// Throws std::runtime_error with a how-to when privileges or cyclictest are missing.
[[nodiscard]] LatencyRun run_latency(const LatencyOptions& options);

[[nodiscard]] std::string format_latency(const LatencyRun& run, const LatencyOptions& options);
[[nodiscard]] report::Json latency_json(const LatencyRun& run, const LatencyOptions& options);

}  // namespace imp::eval
