// Work sharing for loops whose iterations are independent: the calling thread runs the loop's
// chunks itself and helper threads join in when the scheduler gives them a core.
//
//   rt::WorkSharing ws(1);                       // one helper thread (0: no threads, serial)
//   ws.for_each(n, 256, [&](std::size_t begin, std::size_t end) { ... });
//
// The caller never waits for a helper to start: chunks are claimed one at a time from a shared
// counter, so on a loaded machine, where the helper does not get a core, the caller simply runs
// every chunk (the serial loop plus one atomic operation per chunk). It waits only for chunks a
// helper has already claimed. Which thread runs which chunk does not change what a chunk
// computes, so a loop whose chunks write disjoint outputs gives bit-identical results with any
// number of helpers — the property the FEM tracker relies on (tests/shared/rt).
//
// No allocation and no lock per call. A helper stays awake (spinning) for 0.1 ms after a job,
// so the back-to-back calls of one computation (a solver's iterations) find it running, then
// sleeps on an atomic (futex) until the next call wakes it. Not for the control thread:
// for_each may block on a helper's chunk. One caller at a time.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <vector>

namespace imp::rt {

class WorkSharing {
 public:
  /// Starts `helpers` threads (0: for_each runs the loop on the caller alone).
  explicit WorkSharing(int helpers = 0);
  ~WorkSharing();
  WorkSharing(const WorkSharing&) = delete;
  WorkSharing& operator=(const WorkSharing&) = delete;

  [[nodiscard]] int helpers() const { return static_cast<int>(threads_.size()); }

  /// Calls f(begin, end) for consecutive ranges of at most `grain` indices covering [0, n),
  /// each exactly once, on the caller and the helpers; returns when all have returned. With no
  /// helper, or when one range covers it all, a single call f(0, n) on the caller.
  template <class F>
  void for_each(std::size_t n, std::size_t grain, F&& f) {
    using Fn = std::remove_reference_t<F>;
    run(
        n, grain, [](void* ctx, std::size_t b, std::size_t e) { (*static_cast<Fn*>(ctx))(b, e); },
        const_cast<void*>(static_cast<const void*>(&f)));
  }

  /// Chunks run by helpers since construction (a statistic: 0 on a machine with no free core),
  /// complete for every for_each() that has returned.
  [[nodiscard]] std::uint64_t helper_chunks() const {
    return helper_chunks_.load(std::memory_order_relaxed);
  }

 private:
  using Body = void (*)(void* ctx, std::size_t begin, std::size_t end);
  void run(std::size_t n, std::size_t grain, Body body, void* ctx);
  /// Claims and runs chunks of the current job until none is left (`helper`: counted in
  /// helper_chunks()).
  void work(bool helper);
  void helper_loop();

  // The claim word: chunk count in the high half, next chunk in the low half. A helper claims
  // by compare-exchange on the whole word, so a stale helper can only ever claim a chunk of
  // the job the word currently describes, and reads that job's fields after the claim.
  std::atomic<std::uint64_t> claim_{0};
  std::atomic<std::uint32_t> done_{0};        ///< chunks of the current job finished
  std::atomic<std::uint32_t> generation_{0};  ///< bumped per job: what helpers sleep on
  std::atomic<bool> caller_waiting_{false};
  std::atomic<int> sleepers_{0};  ///< helpers asleep on generation_ (run() wakes them)
  std::atomic<bool> quit_{false};
  std::atomic<std::uint64_t> helper_chunks_{0};
  // The job, written by the caller only while no chunk of the previous one is running.
  Body body_ = nullptr;
  void* ctx_ = nullptr;
  std::size_t n_ = 0;
  std::size_t grain_ = 1;
  std::vector<std::thread> threads_;
};

/// f(0, n) on the caller when `ws` is null, else ws->for_each(n, grain, f): for code that
/// shares its loops only when it has been given helpers.
template <class F>
void for_each_shared(WorkSharing* ws, std::size_t n, std::size_t grain, F&& f) {
  if (ws != nullptr) {
    ws->for_each(n, grain, f);
  } else if (n > 0) {
    f(std::size_t{0}, n);
  }
}

}  // namespace imp::rt
