// Lock-free "latest value" handoff between one writer thread and one reader thread.
//
// Three slots: the writer fills its back slot and publishes it by swapping it with the middle
// slot; the reader takes the middle slot when it is newer. Neither side ever waits, the reader
// always holds a complete value (never a torn one), and intermediate values the reader did not
// take are simply overwritten — exactly "the newest complete snapshot" (DESIGN.md section 5).
//
// Slots are allocated once at construction; after that both sides are wait-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

namespace imp::rt {

template <class T>
class TripleBuffer {
 public:
  /// Allocates the three slots (value-initialised). Not real-time: call at configuration.
  TripleBuffer() : slots_(std::make_unique<T[]>(3)) {}

  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // ---- writer thread ----
  /// The slot the writer may fill. Valid until publish().
  T& write_slot() { return slots_[back_]; }

  /// Makes the write slot the newest value and hands the writer a free slot.
  /// @note real-time safe, wait-free
  void publish() {
    const std::uint8_t old = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh),
                                              std::memory_order_acq_rel);
    back_ = old & kIndexMask;
  }

  // ---- reader thread ----
  /// Takes the newest published value if there is one the reader has not seen yet.
  /// Returns true when read_slot() changed. @note real-time safe, wait-free
  bool update() {
    if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndexMask;
    return true;
  }

  /// The value the reader holds (initially a value-initialised T).
  [[nodiscard]] const T& read_slot() const { return slots_[front_]; }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);

  std::unique_ptr<T[]> slots_;
  std::uint8_t back_ = 0;                     // writer-owned
  std::atomic<std::uint8_t> middle_{1};       // shared: index | kFresh
  std::uint8_t front_ = 2;                    // reader-owned
};

}  // namespace imp::rt
