// Allocation and lock guard for fixed-memory tests.
//
// Linking imp_test_alloc_guard into a test executable replaces malloc, calloc, realloc, free,
// aligned_alloc, posix_memalign, memalign and the pthread lock functions with versions that
// forward to glibc and, while a guard is armed on the calling thread, count each call. operator
// new/delete go through malloc/free, so they are counted too.
//
//   imp::test::AllocationGuard guard;      // arms this thread
//   run_ten_thousand_ticks();
//   EXPECT_EQ(guard.counts().allocations, 0u);
//
// Not usable under AddressSanitizer or ThreadSanitizer (they own malloc): such tests carry the
// `fixed_memory` label, which the sanitizer builds do not build.
#pragma once

#include <cstddef>

namespace imp::test {

struct GuardCounts {
  std::size_t allocations = 0;  ///< malloc/calloc/realloc/aligned_alloc/posix_memalign/memalign
  std::size_t frees = 0;        ///< free of a non-null pointer
  std::size_t locks = 0;        ///< pthread mutex/rwlock/spin lock and condition-variable waits
};

/// Arms the guard for the constructing thread until destruction. Guards do not nest.
class AllocationGuard {
 public:
  AllocationGuard();
  ~AllocationGuard();
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;

  /// Counts since construction on the armed thread.
  [[nodiscard]] GuardCounts counts() const;
};

/// Disarms this thread's guard for its lifetime: for a single-threaded test that makes, on the
/// guarded thread, a call that belongs to another thread in the product (a topology hand-off the
/// DDS thread makes, say), so that it is not counted as the tick's.
class GuardPause {
 public:
  GuardPause();
  ~GuardPause();
  GuardPause(const GuardPause&) = delete;
  GuardPause& operator=(const GuardPause&) = delete;

 private:
  bool was_armed_;
};

}  // namespace imp::test
