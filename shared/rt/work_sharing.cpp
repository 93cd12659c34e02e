#include "shared/rt/work_sharing.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "shared/rt/clock.hpp"

namespace imp::rt {

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield" ::: "memory");
#endif
}

constexpr std::uint64_t kLow = 0xffff'ffffULL;
constexpr std::int64_t kHelperSpinNs = 100'000;  ///< a helper stays awake this long after a job
constexpr std::int64_t kCallerSpinNs = 50'000;   ///< the caller spins this long for helpers' chunks

}  // namespace

WorkSharing::WorkSharing(int helpers) {
  if (helpers < 0 || helpers > 64)
    throw std::invalid_argument("WorkSharing: helpers must be in 0..64, got " +
                                std::to_string(helpers));
  threads_.reserve(static_cast<std::size_t>(helpers));
  for (int i = 0; i < helpers; ++i)
    threads_.emplace_back([this] { helper_loop(); });
}

WorkSharing::~WorkSharing() {
  quit_.store(true, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_seq_cst);
  generation_.notify_all();
  for (std::thread& t : threads_)
    t.join();
}

void WorkSharing::work(bool helper) {
  for (;;) {
    std::uint64_t v = claim_.load(std::memory_order_acquire);
    if ((v & kLow) >= (v >> 32)) return;
    if (!claim_.compare_exchange_weak(v, v + 1, std::memory_order_acq_rel,
                                      std::memory_order_acquire))
      continue;
    const std::size_t chunk = static_cast<std::size_t>(v & kLow);
    const std::size_t begin = chunk * grain_;
    body_(ctx_, begin, std::min(n_, begin + grain_));
    // Counted before the chunk is marked done, so that the caller, once it has seen every
    // chunk done (an acquire of done_), sees the count too.
    if (helper) helper_chunks_.fetch_add(1, std::memory_order_relaxed);
    // Dekker with the caller's caller_waiting_ store: it either sees this count or is woken.
    const std::uint32_t finished = done_.fetch_add(1, std::memory_order_seq_cst) + 1;
    if (finished == static_cast<std::uint32_t>(v >> 32) &&
        caller_waiting_.load(std::memory_order_seq_cst))
      done_.notify_one();
  }
}

void WorkSharing::helper_loop() {
  // Generation 0 is the constructor's: a job posted before this thread first ran is new to it.
  std::uint32_t seen = 0;
  for (;;) {
    // The calls of one computation come back to back (a solver's iterations): stay awake for
    // a moment so that the next one finds this helper running, then sleep.
    bool fresh = false;
    const std::int64_t until = monotonic_ns() + kHelperSpinNs;
    for (int i = 0; !fresh; ++i) {
      fresh = generation_.load(std::memory_order_acquire) != seen;
      if ((i & 63) == 63 && monotonic_ns() > until) break;
      cpu_relax();
    }
    if (!fresh) {
      // Dekker with run(): it either sees this sleeper or this sees its new generation.
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      while (generation_.load(std::memory_order_seq_cst) == seen)
        generation_.wait(seen, std::memory_order_seq_cst);
      sleepers_.fetch_sub(1, std::memory_order_relaxed);
    }
    seen = generation_.load(std::memory_order_acquire);
    if (quit_.load(std::memory_order_acquire)) return;
    work(/*helper=*/true);
  }
}

void WorkSharing::run(std::size_t n, std::size_t grain, Body body, void* ctx) {
  if (n == 0) return;
  grain = std::max<std::size_t>(grain, 1);
  const std::size_t chunks = (n + grain - 1) / grain;
  if (threads_.empty() || chunks == 1) {
    body(ctx, 0, n);
    return;
  }
  if (chunks > kLow) throw std::length_error("WorkSharing: more than 2^32 - 1 chunks");
  // No chunk of the previous job runs now (the last call returned after all were done).
  body_ = body;
  ctx_ = ctx;
  n_ = n;
  grain_ = grain;
  done_.store(0, std::memory_order_relaxed);
  caller_waiting_.store(false, std::memory_order_relaxed);
  claim_.store(static_cast<std::uint64_t>(chunks) << 32, std::memory_order_release);
  generation_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
  work(/*helper=*/false);
  const auto total = static_cast<std::uint32_t>(chunks);
  // What is left runs on a helper now: spin briefly (a chunk is short), then sleep.
  const std::int64_t until = monotonic_ns() + kCallerSpinNs;
  for (int i = 0;; ++i) {
    if (done_.load(std::memory_order_acquire) == total) return;
    if ((i & 63) == 63 && monotonic_ns() > until) break;
    cpu_relax();
  }
  caller_waiting_.store(true, std::memory_order_seq_cst);
  for (;;) {
    const std::uint32_t d = done_.load(std::memory_order_seq_cst);
    if (d == total) break;
    done_.wait(d, std::memory_order_seq_cst);
  }
  caller_waiting_.store(false, std::memory_order_relaxed);
}

}  // namespace imp::rt
