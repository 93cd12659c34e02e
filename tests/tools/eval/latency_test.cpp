// imp latency's pieces: percentiles, cyclictest's histogram format, the privilege check, and a
// short real run when this machine grants SCHED_FIFO and has cyclictest.
#include "tools/eval/latency.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tools/eval/process.hpp"
#include "tools/eval/target_loop_latency.hpp"

namespace imp::eval {
namespace {

TEST(Latency, PercentilesFromSamplesUseNearestRank) {
  std::vector<std::int64_t> ns;
  for (int i = 1; i <= 1000; ++i) ns.push_back(i * 1000);  // 1..1000 µs
  const LatencyStats s = stats_from_samples_ns(ns, 20000);
  EXPECT_EQ(s.count, 1000u);
  EXPECT_DOUBLE_EQ(s.p50_us, 500.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 990.0);
  EXPECT_DOUBLE_EQ(s.p999_us, 999.0);
  EXPECT_DOUBLE_EQ(s.max_us, 1000.0);
  EXPECT_DOUBLE_EQ(s.min_us, 1.0);
  EXPECT_NEAR(s.mean_us, 500.5, 1e-9);
  EXPECT_EQ(s.histogram[500], 1u);
  EXPECT_EQ(s.overflows, 0u);
}

TEST(Latency, PercentilesFromHistogramCountOverflowsAsMax) {
  std::vector<std::uint64_t> h(101, 0);
  h[10] = 989;
  h[50] = 10;
  const LatencyStats s = stats_from_histogram(h, 1, 2500.0, 3.0, 11.0);
  EXPECT_EQ(s.count, 1000u);
  EXPECT_DOUBLE_EQ(s.p50_us, 10.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 50.0);
  EXPECT_DOUBLE_EQ(s.p999_us, 50.0);
  const LatencyStats t = stats_from_histogram(h, 20, 2500.0, 3.0, 11.0);
  EXPECT_DOUBLE_EQ(t.p99_us, 2500.0);  // 20 of 1019 samples are overflows
}

TEST(Latency, ParsesCyclictestHistfile) {
  const std::string text =
      "# Histogram\n000032 000001\n000040 000003\n000045 000390\n000090 000005\n"
      "# Total: 000000400\n# Min Latencies: 00032\n# Avg Latencies: 00046\n"
      "# Max Latencies: 02520\n# Histogram Overflows: 00001\n"
      "# Histogram Overflow at cycle number:\n# Thread 0: 00057\n";
  const LatencyStats s = parse_cyclictest_histogram(text);
  EXPECT_EQ(s.count, 400u);
  EXPECT_DOUBLE_EQ(s.max_us, 2520.0);
  EXPECT_DOUBLE_EQ(s.min_us, 32.0);
  EXPECT_DOUBLE_EQ(s.p50_us, 45.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 90.0);
  EXPECT_EQ(s.overflows, 1u);
  EXPECT_THROW((void)parse_cyclictest_histogram("nothing here\n"), std::runtime_error);
}

TEST(Latency, RejectsOptionsOutOfRange) {
  LatencyOptions o;
  o.seconds = 0.1;
  EXPECT_THROW((void)run_latency(o), std::invalid_argument);
  o.seconds = 2;
  o.priority = 100;
  EXPECT_THROW((void)run_latency(o), std::invalid_argument);
  o.priority = 80;
  o.work_us = 4000;
  EXPECT_THROW((void)run_latency(o), std::invalid_argument);
  o.work_us = 20;
  o.phase_us = o.period_us;  // the phase must fall inside the period
  EXPECT_THROW((void)run_latency(o), std::invalid_argument);
  o.phase_us = -2;
  EXPECT_THROW((void)run_latency(o), std::invalid_argument);
}

// Where a loop at `phase_us` ticks in the camera's frame cycle over one whole joint cycle of
// loop and camera [µs].
std::vector<double> phases_in_frame_cycle(double phase_us, double period_us, double rate_hz,
                                          int ticks) {
  const double frame_us = 1e6 / rate_hz;
  std::vector<double> out;
  for (int k = 0; k < ticks; ++k) {
    out.push_back(std::fmod(phase_us + k * period_us, frame_us));
  }
  return out;
}

// The farthest any phase of `a` lies from the nearest of `b`, around the frame cycle [µs].
double farthest_apart(const std::vector<double>& a, const std::vector<double>& b,
                      double frame_us) {
  double worst = 0;
  for (const double x : a) {
    double nearest = frame_us;
    for (const double y : b) {
      const double d = std::abs(x - y);
      nearest = std::min({nearest, d, frame_us - d});
    }
    worst = std::max(worst, nearest);
  }
  return worst;
}

TEST(Latency, DefaultPhaseMeetsTheCameraCycleAtTheSamePhasesAsCyclictest) {
  EXPECT_EQ(default_phase_us(5000, 30.0), 1667);  // 5/3 ms: 20 phases per 100 ms
  EXPECT_EQ(default_phase_us(5000, 29.0), 2414);  // 14 × 5/29 ms
  EXPECT_EQ(default_phase_us(5000, 1000.0), 2000);  // frames every 1 ms: whole milliseconds
  EXPECT_EQ(default_phase_us(5000, 0.0), 2500);   // no camera: half the period
  EXPECT_EQ(default_phase_us(5000, 25.0), 2500);  // 40 ms = 8 periods: no fair distance
  // The property itself: cyclictest at (T − U)/2 and the loop at (T + U)/2 meet the frame cycle
  // at the same phases over a joint cycle (to the µs the distance is rounded to); half the
  // period apart they do not.
  struct Case {
    double rate_hz;
    int ticks;  // loop periods in one joint cycle of loop and camera
  };
  for (const Case c : {Case{30.0, 20}, Case{29.0, 200}, Case{60.0, 20}, Case{15.0, 40}}) {
    SCOPED_TRACE(c.rate_hz);
    const auto u = static_cast<double>(default_phase_us(5000, c.rate_hz));
    const auto cyclictest = phases_in_frame_cycle((5000 - u) / 2, 5000, c.rate_hz, c.ticks);
    const auto loop = phases_in_frame_cycle((5000 + u) / 2, 5000, c.rate_hz, c.ticks);
    const double frame_us = 1e6 / c.rate_hz;
    EXPECT_LT(farthest_apart(cyclictest, loop, frame_us), 1.0);
    EXPECT_LT(farthest_apart(loop, cyclictest, frame_us), 1.0);
    const auto half = phases_in_frame_cycle(3750, 5000, c.rate_hz, c.ticks);
    EXPECT_GT(farthest_apart(phases_in_frame_cycle(1250, 5000, c.rate_hz, c.ticks), half,
                             frame_us),
              40.0);
  }
}

TEST(Latency, PrivilegeRefusalSaysHowToGrant) {
  const std::string why = check_realtime_privileges(80);
  if (why.empty()) GTEST_SKIP() << "this process may use SCHED_FIFO";
  EXPECT_NE(why.find("setcap cap_sys_nice"), std::string::npos);
  EXPECT_NE(why.find("rtprio"), std::string::npos);
}

TEST(Latency, ShortRunMeasuresBothSides) {
  if (!check_realtime_privileges(10).empty()) GTEST_SKIP() << "no SCHED_FIFO here";
  if (!program_exists("cyclictest")) GTEST_SKIP() << "cyclictest (rt-tests) not installed";
  LatencyOptions o;
  o.seconds = 1.0;
  o.priority = 10;  // low: a test must not starve the machine
  o.loop = LoopKind::kReference;
  const LatencyRun run = run_latency(o);
  EXPECT_GT(run.loop.wake.count, 150u);
  EXPECT_GT(run.loop.wake.p50_us, 0.0);
  EXPECT_GE(run.loop.wake.max_us, run.loop.wake.p99_us);
  EXPECT_GE(run.loop.compute.p50_us, 20.0);  // the stand-in compute is 20 µs
  ASSERT_TRUE(run.cyclictest_ran) << run.cyclictest_problem;
  EXPECT_GT(run.cyclictest.count, 150u);
  EXPECT_GT(run.p99_ratio, 0.0);
  EXPECT_NE(format_latency(run, o).find("ratio loop / cyclictest"), std::string::npos);
}

TEST(Latency, TargetLoopRecordsItsOwnHistograms) {
  if (!check_realtime_privileges(10).empty()) GTEST_SKIP() << "no SCHED_FIFO here";
  LatencyOptions o;
  o.seconds = 1.0;
  o.priority = 10;
  const LoopResult r = run_target_loop(o);
  EXPECT_GT(r.wake.count, 150u);
  EXPECT_LE(r.wake.p50_us, r.wake.p99_us);
  EXPECT_LE(r.wake.p99_us, r.wake.max_us + 1e-9);
  EXPECT_GT(r.compute.count, 150u);
  EXPECT_GT(r.compute.max_us, 0.0);
  EXPECT_NE(r.label.find("RealtimeLoop"), std::string::npos);
}

}  // namespace
}  // namespace imp::eval
