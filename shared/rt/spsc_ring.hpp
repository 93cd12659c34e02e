// Bounded lock-free single-producer / single-consumer ring (telemetry leaving the control
// thread, commands entering it). Capacity is a compile-time power of two; storage is inline.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <new>

namespace imp::rt {

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::atomic<std::size_t>::is_always_lock_free);

 public:
  /// Producer: copies `value` in; false (and counted) when full. @note real-time safe
  bool push(const T& value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == N) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == N) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    items_[head & (N - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: moves the oldest value out; false when empty. @note real-time safe
  bool pop(T& out) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    out = items_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Values the producer could not push because the ring was full.
  [[nodiscard]] std::size_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] static constexpr std::size_t capacity() { return N; }

 private:
  static constexpr std::size_t kLine = 64;
  alignas(kLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_ = 0;  // producer's view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_ = 0;  // consumer's view of head_
  alignas(kLine) std::atomic<std::size_t> dropped_{0};
  std::array<T, N> items_{};
};

}  // namespace imp::rt
