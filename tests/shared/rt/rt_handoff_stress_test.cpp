// The lock-free handoffs under two threads (run under ThreadSanitizer by tools/test): a writer
// publishing snapshots as fast as it can (10⁶ publications) against a reader that takes the
// newest each time it polls. Each value carries a
// checksum of its payload, so a torn read (half old, half new) cannot go unnoticed; sequence
// numbers must never go backwards. The SPSC ring is checked the same way (FIFO, no loss except
// drops the producer sees as refused pushes).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <thread>

#include "shared/rt/spsc_ring.hpp"
#include "shared/rt/triple_buffer.hpp"

namespace imp::rt {
namespace {

struct Payload {
  std::uint64_t sequence = 0;
  std::array<std::uint64_t, 61> words{};
  std::uint64_t checksum = 0;

  void fill(std::uint64_t seq) {
    sequence = seq;
    std::uint64_t x = seq * 0x9E3779B97F4A7C15ULL + 1;
    std::uint64_t sum = seq;
    for (auto& w : words) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      w = x;
      sum = sum * 31 + w;
    }
    checksum = sum;
  }
  [[nodiscard]] bool intact() const {
    std::uint64_t sum = sequence;
    for (const auto w : words)
      sum = sum * 31 + w;
    return sum == checksum;
  }
};

TEST(TripleBufferStress, MillionExchangesNeverTearAndNeverGoBack) {
  // The writer publishes 10⁶ times (each publish exchanges the back buffer); the reader takes
  // whatever is newest as often as it can and checks every payload it sees. Bounded by the
  // writer's count, not by how the scheduler interleaves the two threads on a busy machine.
  constexpr std::uint64_t kExchanges = 1'000'000;
  TripleBuffer<Payload> tb;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> published{0};
  std::thread writer([&] {
    for (std::uint64_t seq = 1; seq <= kExchanges; ++seq) {
      tb.write_slot().fill(seq);
      tb.publish();
      published.store(seq, std::memory_order_relaxed);
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t taken = 0, torn = 0, backwards = 0, last = 0;
  auto check = [&] {
    const Payload& p = tb.read_slot();
    if (!p.intact()) ++torn;
    if (p.sequence <= last) ++backwards;
    last = p.sequence;
    ++taken;
  };
  while (!done.load(std::memory_order_acquire)) {
    if (tb.update()) check();
  }
  writer.join();
  if (tb.update()) check();  // the last publication
  std::printf("%llu exchanges taken by the reader, %llu publications\n",
              static_cast<unsigned long long>(taken),
              static_cast<unsigned long long>(published.load()));
  EXPECT_EQ(last, kExchanges) << "the reader must end on the newest publication";
  EXPECT_GT(taken, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GE(published.load(), kExchanges);
}

TEST(SpscRingStress, MillionItemsArriveInOrderAndIntact) {
  constexpr std::uint64_t kItems = 1'000'000;
  SpscRing<Payload, 256> ring;
  std::thread producer([&] {
    Payload p;
    for (std::uint64_t seq = 1; seq <= kItems; ++seq) {
      p.fill(seq);
      while (!ring.push(p))
        std::this_thread::yield();  // full: retry (counted in dropped())
    }
  });
  std::uint64_t received = 0, torn = 0, out_of_order = 0, last = 0;
  Payload p;
  while (received < kItems) {
    if (!ring.pop(p)) {
      std::this_thread::yield();
      continue;
    }
    if (!p.intact()) ++torn;
    if (p.sequence != last + 1) ++out_of_order;
    last = p.sequence;
    ++received;
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_FALSE(ring.pop(p));
}

}  // namespace
}  // namespace imp::rt
