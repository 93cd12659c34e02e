// `imp bench`: every Google Benchmark executable of the build in one table, each benchmark's
// median beside its baseline measured in the same run, and their ratio (docs/benchmarks.md).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "tools/eval/bench_runner.hpp"
#include "tools/imp/command.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp bench [--json] [--filter RE] [options]\n"
    "\n"
    "Finds the benchmark executables of the build (every *_bench under the build folder),\n"
    "runs each with --benchmark_format=json and prints one table: benchmark, median of the\n"
    "repetitions, its baseline's median (a benchmark named <first segment>_Baseline[/args] in\n"
    "the same executable, run in the same process), and the ratio median / baseline.\n"
    "\n"
    "options:\n"
    "  --json             print JSON (keys: docs/benchmarks.md) instead of the table\n"
    "  --filter RE        only benchmarks whose \"executable/benchmark\" matches the ECMAScript\n"
    "                     regex RE (their baselines come along)\n"
    "  --repetitions N    repetitions per benchmark, the median is over them (default 5)\n"
    "  --min-time S       --benchmark_min_time per repetition, seconds (default: library's)\n"
    "  --timeout S        give up on an executable after S seconds (default 600)\n"
    "  --build-dir DIR    build tree to search (default: the one this imp was built in)\n"
    "  --realtime P       run each executable under SCHED_FIFO priority P (1..99, chrt -f),\n"
    "                     pinned to the last CPU (taskset), as the control thread runs on a\n"
    "                     board; needs root or CAP_SYS_NICE. The table's header says so\n"
    "  --list             list the executables found and exit\n"
    "  -h, --help         this text\n";

std::string default_build_dir() {
  // imp lives in <build>/bin/imp.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) return exe.parent_path().parent_path().string();
  return "build";
}

void print_progress(const std::string& line) { std::fprintf(stderr, "imp bench: %s\n", line.c_str()); }

int run_bench(int argc, char** argv) {
  eval::BenchOptions options;
  options.build_dir = default_build_dir();
  bool json = false;
  bool list = false;
  ArgReader args(argc, argv, "imp bench");
  while (args.next()) {
    if (args.help()) {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (args.flag("--json")) {
      json = true;
    } else if (args.flag("--list")) {
      list = true;
    } else if (args.is("--filter")) {
      options.filter = args.value();
    } else if (args.is("--repetitions")) {
      options.repetitions = static_cast<int>(args.integer(1, 1000));
    } else if (args.is("--min-time")) {
      options.min_time_s = args.number(0.001, 1e6);
    } else if (args.is("--timeout")) {
      options.timeout_s = args.number(0.001, 1e6);
    } else if (args.is("--realtime")) {
      options.realtime_priority = static_cast<int>(args.integer(1, 99));
    } else if (args.is("--build-dir")) {
      options.build_dir = args.value();
    } else {
      args.unknown();
    }
  }
  if (list) {
    for (const std::string& e : eval::find_bench_executables(options.build_dir)) {
      std::printf("%s\n", e.c_str());
    }
    return 0;
  }
  const eval::BenchRun run = eval::run_benchmarks(options, json ? nullptr : print_progress);
  if (run.executables_found.empty()) {
    std::fprintf(stderr,
                 "imp bench: no *_bench executable under %s (configure with "
                 "-DIMP_BUILD_BENCHMARKS=ON and build them, or give --build-dir)\n",
                 options.build_dir.c_str());
    return 1;
  }
  if (json) {
    std::fputs(eval::bench_json(run).dump().c_str(), stdout);
  } else {
    std::fputs(eval::format_bench_table(run).c_str(), stdout);
  }
  return run.problems.empty() ? 0 : 1;
}

const Registrar kRegistrar({"bench", "run every benchmark; medians, baselines and ratios",
                            &run_bench});

}  // namespace
}  // namespace imp::cli
