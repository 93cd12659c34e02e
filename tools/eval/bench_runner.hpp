// `imp bench`: finds the project's Google Benchmark executables (imp_benchmark targets, named
// *_bench, under the build tree's tests/), runs each with --benchmark_format=json and collects
// the median of every benchmark beside its baseline measured in the same run.
//
// Baseline convention (docs/benchmarks.md): in the same executable, a benchmark whose first
// name segment ends in "_Baseline" is the baseline of the benchmark with the same name without
// that suffix: BM_Segment_Baseline/640 for BM_Segment/640, or BM_Segment_Baseline (no
// arguments) for every BM_Segment/*. ratio = median(benchmark) / median(baseline).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tools/report/json.hpp"

namespace imp::eval {

struct BenchOptions {
  std::string build_dir;       ///< the build tree to search (executables under it)
  std::string filter;          ///< ECMAScript regex on "executable/benchmark"; empty: all
  int repetitions = 5;         ///< --benchmark_repetitions; the median is over these
  double min_time_s = 0.0;     ///< --benchmark_min_time (0: the library's default)
  double timeout_s = 600.0;    ///< per executable
  std::string work_dir;        ///< where the JSON outputs go (empty: a temporary folder)
  /// > 0: run each executable as the control thread runs on a board, under SCHED_FIFO at this
  /// priority (chrt -f) and pinned to the last online CPU (taskset); 0: as an ordinary process.
  int realtime_priority = 0;
};

struct BenchResult {
  std::string executable;  ///< file name, e.g. "segmenter_bench"
  std::string name;        ///< benchmark run name, e.g. "BM_Segment/640"
  double median_ns = 0.0;  ///< real time per iteration
  double cpu_median_ns = 0.0;
  std::size_t repetitions = 0;
  std::vector<std::pair<std::string, double>> counters;  ///< user counters of the median row
  bool is_baseline = false;
  std::string baseline;  ///< the baseline's name, empty when none
  std::optional<double> baseline_ns;
  [[nodiscard]] std::optional<double> ratio() const {
    if (!baseline_ns || !(*baseline_ns > 0.0)) return std::nullopt;
    return median_ns / *baseline_ns;
  }
};

struct BenchRun {
  std::vector<std::string> executables_found;
  std::vector<BenchResult> results;
  std::vector<std::string> problems;  ///< executables that failed, timed out, bad output
  int realtime_priority = 0;          ///< BenchOptions::realtime_priority of the run
};

/// Every executable file named *_bench under `build_dir` (CMakeFiles skipped), sorted.
[[nodiscard]] std::vector<std::string> find_bench_executables(const std::string& build_dir);

/// Parses one executable's --benchmark_format=json output into results (medians of the
/// repetitions, or the single iteration row without repetitions) and pairs baselines.
/// Throws std::runtime_error on malformed JSON.
[[nodiscard]] std::vector<BenchResult> parse_benchmark_json(const std::string& executable,
                                                            const std::string& json_text);

/// The name of the baseline of `name` among `names`, or empty.
[[nodiscard]] std::string baseline_of(const std::string& name,
                                      const std::vector<std::string>& names);

/// Finds, lists (--benchmark_list_tests), filters and runs. `progress` (may be null) is called
/// with a line before each executable runs.
[[nodiscard]] BenchRun run_benchmarks(const BenchOptions& options,
                                      void (*progress)(const std::string& line) = nullptr);

/// The table: benchmark, median, baseline, ratio, counters.
[[nodiscard]] std::string format_bench_table(const BenchRun& run);
/// {"schema": "imp-bench/1", "benchmarks": [...], "problems": [...]}
[[nodiscard]] report::Json bench_json(const BenchRun& run);
/// "12.3 ns", "4.56 µs", "7.89 ms".
[[nodiscard]] std::string format_duration_ns(double ns);

}  // namespace imp::eval
