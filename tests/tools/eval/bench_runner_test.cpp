// imp bench's pieces: discovery, Google Benchmark JSON parsing, baseline pairing, a real run
// against a fake benchmark executable (a shell script that answers like one).
#include "tools/eval/bench_runner.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace imp::eval {
namespace {
namespace fs = std::filesystem;

constexpr const char* kJson = R"({
  "context": {"num_cpus": 2},
  "benchmarks": [
    {"name": "BM_Tick/8192_median", "run_name": "BM_Tick/8192", "run_type": "aggregate",
     "repetitions": 5, "aggregate_name": "median", "real_time": 4.0, "cpu_time": 3.9,
     "time_unit": "us", "fps": 250000},
    {"name": "BM_Tick/8192_mean", "run_name": "BM_Tick/8192", "run_type": "aggregate",
     "repetitions": 5, "aggregate_name": "mean", "real_time": 9.0, "cpu_time": 9.0,
     "time_unit": "us"},
    {"name": "BM_Tick_Baseline/8192_median", "run_name": "BM_Tick_Baseline/8192",
     "run_type": "aggregate", "repetitions": 5, "aggregate_name": "median",
     "real_time": 40.0, "cpu_time": 40.0, "time_unit": "us"},
    {"name": "BM_Grab/640_median", "run_name": "BM_Grab/640", "run_type": "aggregate",
     "repetitions": 5, "aggregate_name": "median", "real_time": 2.0, "cpu_time": 2.0,
     "time_unit": "ms"},
    {"name": "BM_Grab_Baseline_median", "run_name": "BM_Grab_Baseline", "run_type": "aggregate",
     "repetitions": 5, "aggregate_name": "median", "real_time": 50.0, "cpu_time": 50.0,
     "time_unit": "ms"},
    {"name": "BM_Alone_median", "run_name": "BM_Alone", "run_type": "aggregate",
     "repetitions": 5, "aggregate_name": "median", "real_time": 7.0, "cpu_time": 7.0,
     "time_unit": "ns"}
  ]})";

TEST(BenchRunner, ParsesMediansAndPairsBaselines) {
  const auto rows = parse_benchmark_json("x_bench", kJson);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].name, "BM_Tick/8192");
  EXPECT_DOUBLE_EQ(rows[0].median_ns, 4000.0);  // the median, not the mean
  EXPECT_EQ(rows[0].repetitions, 5u);
  EXPECT_EQ(rows[0].baseline, "BM_Tick_Baseline/8192");
  ASSERT_TRUE(rows[0].ratio());
  EXPECT_DOUBLE_EQ(*rows[0].ratio(), 0.1);
  ASSERT_EQ(rows[0].counters.size(), 1u);
  EXPECT_EQ(rows[0].counters[0].first, "fps");
  EXPECT_TRUE(rows[1].is_baseline);
  EXPECT_FALSE(rows[1].ratio());
  EXPECT_EQ(rows[2].baseline, "BM_Grab_Baseline");  // family baseline without arguments
  EXPECT_DOUBLE_EQ(*rows[2].ratio(), 0.04);
  EXPECT_FALSE(rows[4].ratio());
}

TEST(BenchRunner, SingleRunWithoutRepetitionsUsesTheIterationRow) {
  const auto rows = parse_benchmark_json("y_bench", R"({"benchmarks": [
    {"name": "BM_A", "run_name": "BM_A", "run_type": "iteration", "real_time": 12,
     "cpu_time": 11, "time_unit": "ns", "iterations": 1000}]})");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_DOUBLE_EQ(rows[0].median_ns, 12.0);
}

TEST(BenchRunner, MalformedOutputThrows) {
  EXPECT_THROW((void)parse_benchmark_json("z", "{\"benchmarks\": [}"), std::runtime_error);
  EXPECT_THROW((void)parse_benchmark_json("z", "{}"), std::runtime_error);
}

TEST(BenchRunner, FindsRunsAndFiltersExecutables) {
  const fs::path dir = fs::temp_directory_path() / ("imp_bench_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "tests/a");
  fs::create_directories(dir / "tests/a/CMakeFiles/x_bench.dir");
  const fs::path exe = dir / "tests/a/fake_bench";
  {
    // Answers --benchmark_list_tests and otherwise prints the JSON (filter ignored).
    std::ofstream f(exe);
    f << "#!/bin/sh\nfor a in \"$@\"; do case \"$a\" in --benchmark_list_tests=true) "
         "printf 'BM_Tick/8192\\nBM_Tick_Baseline/8192\\nBM_Alone\\n'; exit 0;; esac; done\n"
         "cat <<'JSON'\n"
      << kJson << "\nJSON\n";
  }
  fs::permissions(exe, fs::perms::owner_all);
  std::ofstream(dir / "tests/a/not_a_benchmark") << "x";
  std::ofstream(dir / "tests/a/CMakeFiles/x_bench.dir/inner_bench") << "x";
  const auto found = find_bench_executables(dir.string());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(fs::path(found[0]).filename(), "fake_bench");

  BenchOptions o;
  o.build_dir = dir.string();
  o.filter = "Tick/";
  o.repetitions = 3;
  const BenchRun run = run_benchmarks(o);
  EXPECT_TRUE(run.problems.empty()) << run.problems.front();
  ASSERT_FALSE(run.results.empty());
  const std::string table = format_bench_table(run);
  EXPECT_NE(table.find("fake_bench: BM_Tick/8192"), std::string::npos) << table;
  EXPECT_NE(table.find("0.1×"), std::string::npos) << table;
  const report::Json j = bench_json(run);
  EXPECT_EQ(j.find("schema")->as_string(), "imp-bench/1");

  EXPECT_EQ(j.find("realtime_priority")->as_number(), 0.0);

  // --realtime: the same executable under chrt -f / taskset, said in the table and the JSON.
  // Without the privilege chrt fails, and that is reported as a problem, not hidden.
  o.realtime_priority = 1;
  const BenchRun rt_run = run_benchmarks(o);
  if (rt_run.problems.empty()) {
    ASSERT_FALSE(rt_run.results.empty());
    EXPECT_NE(format_bench_table(rt_run).find("under SCHED_FIFO priority 1"), std::string::npos);
    EXPECT_EQ(bench_json(rt_run).find("realtime_priority")->as_number(), 1.0);
  } else {
    EXPECT_TRUE(rt_run.results.empty());
    EXPECT_NE(rt_run.problems.front().find("fake_bench"), std::string::npos);
  }
  o.realtime_priority = 0;

  o.filter = "NoSuchBenchmark";
  EXPECT_TRUE(run_benchmarks(o).results.empty());
  o.filter = "([";
  EXPECT_THROW((void)run_benchmarks(o), std::runtime_error);
  fs::remove_all(dir);
}

TEST(BenchRunner, FormatsDurations) {
  EXPECT_EQ(format_duration_ns(12.34), "12.3 ns");
  EXPECT_EQ(format_duration_ns(4567.0), "4.57 µs");
  EXPECT_EQ(format_duration_ns(7.891e6), "7.89 ms");
}

}  // namespace
}  // namespace imp::eval
