// Single-threaded semantics of the real-time primitives: TripleBuffer (latest value, never
// torn, intermediate values dropped), SpscRing (FIFO, bounded, drops counted), Histogram.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "shared/rt/clock.hpp"
#include "shared/rt/histogram.hpp"
#include "shared/rt/recent_samples.hpp"
#include "shared/rt/spsc_ring.hpp"
#include "shared/rt/triple_buffer.hpp"

namespace imp::rt {
namespace {

TEST(TripleBuffer, ReaderSeesOnlyTheNewestPublishedValue) {
  TripleBuffer<int> tb;
  EXPECT_FALSE(tb.update());
  EXPECT_EQ(tb.read_slot(), 0);
  for (int v = 1; v <= 3; ++v) {
    tb.write_slot() = v;
    tb.publish();
  }
  EXPECT_TRUE(tb.update());
  EXPECT_EQ(tb.read_slot(), 3);  // 1 and 2 were overwritten, never queued
  EXPECT_FALSE(tb.update());     // nothing new: the reader keeps its value
  EXPECT_EQ(tb.read_slot(), 3);
  tb.write_slot() = 4;
  EXPECT_FALSE(tb.update());  // unpublished writes are invisible
  tb.publish();
  EXPECT_TRUE(tb.update());
  EXPECT_EQ(tb.read_slot(), 4);
}

TEST(TripleBuffer, WriterNeverGetsTheSlotTheReaderHolds) {
  TripleBuffer<int> tb;
  for (int round = 0; round < 100; ++round) {
    tb.write_slot() = round;
    tb.publish();
    if (round % 3 == 0) {
      ASSERT_TRUE(tb.update());
      const int* held = &tb.read_slot();
      EXPECT_NE(&tb.write_slot(), held);
      tb.write_slot() = -1;  // scribbling on the write slot leaves the reader's value alone
      EXPECT_EQ(*held, round);
    }
  }
}

TEST(SpscRing, IsFifoBoundedAndCountsDrops) {
  SpscRing<int, 8> ring;
  EXPECT_EQ(ring.capacity(), 8u);
  int out = 0;
  EXPECT_FALSE(ring.pop(out));
  for (int i = 0; i < 8; ++i)
    EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  EXPECT_FALSE(ring.push(100));
  EXPECT_EQ(ring.dropped(), 2u);
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.pop(out));
  // Wrap-around many times.
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.push(i));
    ASSERT_TRUE(ring.pop(out));
    ASSERT_EQ(out, i);
  }
}

TEST(Histogram, QuantilesAreExactToTheBucketWidth) {
  Histogram h;
  for (int us = 1; us <= 1000; ++us)
    h.record(us * kNsPerUs - 500);  // 0.5, 1.5, … 999.5 µs
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(static_cast<double>(h.quantile_ns(0.5)), 500e3, 1.01e3);
  EXPECT_NEAR(static_cast<double>(h.quantile_ns(0.999)), 999e3, 1.01e3);
  EXPECT_EQ(h.quantile_ns(1.0), h.max_ns());
  EXPECT_EQ(h.max_ns(), 999'500);
  h.record(-5);
  EXPECT_EQ(h.min_ns(), 0);
}

TEST(Clock, SecondsAndNanosecondsRoundTrip) {
  EXPECT_EQ(s_to_ns(0.15), 150'000'000);
  EXPECT_EQ(s_to_ns(-0.005), -5'000'000);
  EXPECT_DOUBLE_EQ(ns_to_s(2'500'000'000), 2.5);
  const std::int64_t a = monotonic_ns();
  sleep_until_ns(a + 2 * kNsPerMs);
  EXPECT_GE(monotonic_ns() - a, 2 * kNsPerMs);
}

// A deadline the kernel refuses (before the epoch) is in the past: it must return, not retry
// forever (a busy loop at real-time priority would starve the core). The test would hang.
TEST(Clock, SleepUntilAPastOrNegativeDeadlineReturnsAtOnce) {
  const std::int64_t a = monotonic_ns();
  sleep_until_ns(-1);
  sleep_until_ns(-3 * kNsPerSecond - 7);
  sleep_until_ns(a - kNsPerMs);
  EXPECT_LT(monotonic_ns() - a, kNsPerSecond);
}

}  // namespace
}  // namespace imp::rt

namespace imp::rt {
namespace {

TEST(RecentSamples, QuantilesAreExactOverTheSamplesKept) {
  RecentSamples s(1000);
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.quantile(0.5), 0.0);
  for (int i = 100; i >= 1; --i) s.add(i);  // 1..100, in reverse
  EXPECT_EQ(s.quantile(0.0), 1.0);
  EXPECT_EQ(s.quantile(0.5), 50.0);   // nearest rank below: index 49 of 0..99
  EXPECT_EQ(s.quantile(0.99), 99.0);  // index 98
  EXPECT_EQ(s.quantile(1.0), 100.0);
  EXPECT_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
}

TEST(RecentSamples, ALongRunKeepsOnlyTheLastCapacitySamples) {
  RecentSamples s(10);
  for (int i = 0; i < 1000; ++i) s.add(i < 990 ? 1e6 : i);  // the last ten: 990..999
  EXPECT_EQ(s.added(), 1000u);
  EXPECT_EQ(s.quantile(0.0), 990.0);
  EXPECT_EQ(s.quantile(1.0), 999.0);
}

}  // namespace
}  // namespace imp::rt
