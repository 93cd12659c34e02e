// The guard must be able to fail: it sees allocations and locks that do happen.
#include "tests/support/alloc_guard.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <vector>

namespace imp::test {
namespace {

TEST(AllocationGuard, CountsHeapAllocationsOnTheArmedThread) {
  AllocationGuard guard;
  auto v = std::make_unique<std::vector<int>>(100);
  v->push_back(1);
  v.reset();
  EXPECT_GE(guard.counts().allocations, 2u);
  EXPECT_GE(guard.counts().frees, 2u);
}

TEST(AllocationGuard, CountsMutexLocks) {
  std::mutex m;
  AllocationGuard guard;
  { std::lock_guard<std::mutex> lock(m); }
  EXPECT_EQ(guard.counts().locks, 1u);
}

TEST(AllocationGuard, StackWorkCountsNothing) {
  AllocationGuard guard;
  volatile double sum = 0;
  for (int i = 0; i < 1000; ++i) sum = sum + i;
  EXPECT_EQ(guard.counts().allocations, 0u);
  EXPECT_EQ(guard.counts().locks, 0u);
}

}  // namespace
}  // namespace imp::test
