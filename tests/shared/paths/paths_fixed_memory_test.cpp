// Sampling a path is on the control tick: no heap allocation, no lock, for monotonic time and
// after jumps.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shared/paths/path.hpp"
#include "shared/paths/path_builders.hpp"
#include "tests/support/alloc_guard.hpp"

namespace imp::paths {
namespace {

TEST(PathsFixedMemory, SamplingAllocatesNothing) {
  static Path path;  // 4096 segments: too large for the test's stack
  const double az[] = {0.0, std::numbers::pi / 2};
  ASSERT_EQ(build_combined({0, 0}, 0.025, az, 0.01, 0.03, path), PathError::kOk);
  PathCursor cursor;
  double sum = 0.0;
  test::AllocationGuard guard;
  for (int i = 0; i < 200000; ++i) {
    const double t = (i % 1000 == 999) ? 0.5 : i * 0.005;  // monotonic with a jump back
    sum += sample(path, t, cursor).point.x();
  }
  const test::GuardCounts counts = guard.counts();
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.locks, 0u);
  EXPECT_TRUE(std::isfinite(sum));
}

}  // namespace
}  // namespace imp::paths
