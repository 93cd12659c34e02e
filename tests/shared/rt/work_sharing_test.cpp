// rt::WorkSharing: every index exactly once whatever the helpers do, results bit-identical to
// the serial loop, helpers that really take chunks when the caller leaves them room, and calls
// back to back (as a solver makes them). Also run under ThreadSanitizer (label tsan).
#include "shared/rt/work_sharing.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "tests/support/concurrency_probe.hpp"

namespace imp::rt {
namespace {

TEST(WorkSharing, RunsEveryIndexExactlyOnce) {
  IMP_SKIP_UNLESS_THREADS_START();
  for (const int helpers : {0, 1, 3}) {
    WorkSharing ws(helpers);
    EXPECT_EQ(ws.helpers(), helpers);
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{256},
                                std::size_t{1000}, std::size_t{4099}}) {
      for (const std::size_t grain :
           {std::size_t{0}, std::size_t{1}, std::size_t{64}, std::size_t{5000}}) {
        auto hits = std::make_unique<std::atomic<int>[]>(n + 1);
        std::atomic<std::size_t> calls{0};
        ws.for_each(n, grain, [&](std::size_t b, std::size_t e) {
          EXPECT_LT(b, e);
          EXPECT_LE(e, n);
          if (helpers > 0) {
            EXPECT_LE(e - b, std::max<std::size_t>(grain, 1));
          }
          for (std::size_t i = b; i < e; ++i)
            hits[i].fetch_add(1, std::memory_order_relaxed);
          calls.fetch_add(1, std::memory_order_relaxed);
        });
        for (std::size_t i = 0; i < n; ++i)
          ASSERT_EQ(hits[i].load(), 1) << "index " << i << " of " << n << ", grain " << grain
                                       << ", " << helpers << " helpers";
        const std::size_t g = std::max<std::size_t>(grain, 1);
        EXPECT_EQ(calls.load(), helpers == 0 ? (n > 0 ? 1U : 0U) : (n + g - 1) / g);
      }
    }
  }
}

TEST(WorkSharing, GivesTheSerialLoopsResultsBitForBit) {
  IMP_SKIP_UNLESS_THREADS_START();
  const std::size_t n = 20'000;
  std::vector<double> in(n);
  for (std::size_t i = 0; i < n; ++i)
    in[i] = std::sin(0.37 * static_cast<double>(i)) * 1e3;
  auto body = [&](std::vector<double>& out) {
    return [&in, &out](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        double acc = in[i];
        for (std::size_t k = 0; k < 20; ++k)
          acc = std::sqrt(std::abs(acc) + 1.0) * 1.0000001 + in[(i + k) % in.size()];
        out[i] = acc;
      }
    };
  };
  std::vector<double> serial(n), shared(n);
  WorkSharing none(0);
  none.for_each(n, 128, body(serial));
  WorkSharing two(2);
  for (int round = 0; round < 20; ++round) {
    std::fill(shared.begin(), shared.end(), 0.0);
    two.for_each(n, 128, body(shared));
    ASSERT_EQ(0, std::memcmp(serial.data(), shared.data(), n * sizeof(double))) << round;
  }
}

// Each chunk sleeps, so the caller leaves its core to the helper: the helper must take some.
// (A loaded machine makes the helper slower, not absent: 40 chunks of 2 ms give it 80 ms.)
TEST(WorkSharing, HelpersTakeChunksWhenTheCallerLeavesThemRoom) {
  IMP_SKIP_UNLESS_THREADS_START();
  WorkSharing ws(1);
  std::atomic<int> on_helper{0};
  const std::thread::id caller = std::this_thread::get_id();
  ws.for_each(40, 1, [&](std::size_t, std::size_t) {
    if (std::this_thread::get_id() != caller) on_helper.fetch_add(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  });
  EXPECT_GT(on_helper.load(), 0);
  EXPECT_EQ(ws.helper_chunks(), static_cast<std::uint64_t>(on_helper.load()));
}

// Many short calls back to back, as a conjugate-gradient solve makes them, with sums checked:
// a chunk run twice, lost, or run with the previous call's body would change the total.
TEST(WorkSharing, SurvivesManyShortCallsBackToBack) {
  IMP_SKIP_UNLESS_THREADS_START();
  WorkSharing ws(2);
  std::vector<std::uint64_t> out(3000);
  for (std::uint64_t call = 1; call <= 20'000; ++call) {
    const std::size_t n = 1 + call % 3000;
    ws.for_each(n, 97, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        out[i] = call * (i + 1);
    });
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i)
      sum += out[i];
    ASSERT_EQ(sum, call * (n * (n + 1) / 2)) << "call " << call;
  }
}

TEST(WorkSharing, RefusesANegativeOrHugeHelperCount) {
  EXPECT_THROW(WorkSharing(-1), std::invalid_argument);
  EXPECT_THROW(WorkSharing(65), std::invalid_argument);
}

}  // namespace
}  // namespace imp::rt
