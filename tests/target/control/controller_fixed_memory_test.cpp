// Fixed memory: 100 000 full controller ticks — snapshot handoffs from a producer thread (or
// between ticks on the control thread), a topology swap, every mode (WAIT_TOPOLOGY, TRACKING,
// STALE, HOLD, TEACH, FAULT) and the fault path with its recovery — allocate nothing and take no
// lock on the control thread.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <set>
#include <thread>

#include "shared/paths/path_builders.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/concurrency_probe.hpp"
#include "tests/target/control/controller_harness.hpp"

namespace imp::control {
namespace {

// Where the snapshots come from: another thread (as the DDS listener does on the board), or the
// control thread itself between ticks (which also proves the offers allocation-free).
enum class Offers { kFromAnotherThread, kBetweenTicks };

void run_every_mode(Offers offers) {
  ControllerConfig config;
  test::ControllerHarness h(config);
  auto patch2 = test::make_sphere_cap_patch(0.11, 0.045, 0.005, test::kBalloonCenter);
  patch2->topology.session_id = 2;
  Task task;
  ASSERT_EQ(paths::build_circle({0, 0}, 0.025, 0.02, 0.0, false, 0.03, task.path),
            paths::PathError::kOk);
  ASSERT_EQ(h.controller->set_task(task), OfferStatus::kOk);
  h.offer_topology();

  // A snapshot request is answered with capture time = the virtual clock of the request, and one
  // topology-swap request. The producer thread answers as fast as it can; the control thread
  // never waits for it: when it lags, the snapshots are older and the modes say so.
  std::atomic<std::int64_t> request_time{0};
  std::atomic<std::uint64_t> requests{0}, answers{0};
  std::atomic<bool> swap{false}, done{false};
  std::uint64_t served = 0;
  std::uint64_t seq = 0;
  bool swapped = false;
  auto answer = [&](std::uint64_t r) {
    if (swap.load(std::memory_order_acquire) && !swapped) {
      // The topology hand-off validates the new mesh and may allocate: it is the DDS thread's
      // work, not the tick's (the snapshot offers below stay counted).
      const test::GuardPause not_the_tick;
      EXPECT_EQ(h.controller->offer_topology(patch2->topology), OfferStatus::kOk);
      swapped = true;
    }
    const test::PatchFixture& p = swapped ? *patch2 : *h.patch;
    EXPECT_EQ(
        h.controller->offer_snapshot(p.state, request_time.load(), ++seq, p.topology.session_id),
        OfferStatus::kOk);
    served = r;
    answers.fetch_add(1, std::memory_order_relaxed);
  };
  std::thread producer;
  if (offers == Offers::kFromAnotherThread) {
    producer = std::thread([&] {
      while (!done.load(std::memory_order_acquire)) {
        const std::uint64_t r = requests.load(std::memory_order_acquire);
        if (r == served) {
          std::this_thread::sleep_for(std::chrono::microseconds(50));
          continue;
        }
        answer(r);
      }
    });
  }

  constexpr int kTicks = 100'000;
  constexpr int kCycle = 10'000;  // 50 s of virtual time per cycle, 10 cycles
  std::array<std::uint64_t, 6> mode_ticks{};
  std::uint64_t snapshot_requests = 0;
  test::GuardCounts counts;
  {
    test::AllocationGuard guard;
    for (int i = 0; i < kTicks; ++i) {
      const int c = i % kCycle;
      const bool outage = c >= 2000 && c < 2600;  // 3 s: STALE then HOLD
      if (i == 5 * kCycle) swap.store(true, std::memory_order_release);
      if (c == 4000) h.controller->request_mode(ModeRequest::kTeach);
      if (c == 4600) h.controller->request_mode(ModeRequest::kTrack);
      if (c == 6000) h.actuators->motor(1).silent = true;  // → FAULT (CAN timeout)
      if (c == 6100) h.actuators->motor(1).silent = false;
      if (c == 6110) h.controller->request_mode(ModeRequest::kClearFault);
      if (!outage && i % 7 == 0) {
        request_time.store(h.now_ns, std::memory_order_release);
        const std::uint64_t r = requests.fetch_add(1, std::memory_order_acq_rel) + 1;
        ++snapshot_requests;
        if (offers == Offers::kBetweenTicks) answer(r);
      }
      ++mode_ticks[static_cast<std::size_t>(h.tick())];
      Telemetry t;
      while (h.controller->pop_telemetry(t)) {
      }
    }
    counts = guard.counts();
  }
  done.store(true, std::memory_order_release);
  if (producer.joinable()) producer.join();

  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.frees, 0u);
  EXPECT_EQ(counts.locks, 0u);
  for (std::size_t m = 0; m < mode_ticks.size(); ++m)
    EXPECT_GT(mode_ticks[m], 0u) << "mode " << to_string(static_cast<Mode>(m)) << " never ran";
  const TickCounters& k = h.controller->counters();
  EXPECT_EQ(k.ticks, static_cast<std::uint64_t>(kTicks));
  EXPECT_EQ(k.topology_swaps, 2u);
  EXPECT_EQ(k.faults, 10u);
  EXPECT_GT(k.teach_samples, 0u);
  EXPECT_GT(k.snapshots_used, 0u);
  std::printf("%llu snapshot requests, %llu answered, %llu taken by the control thread\n",
              static_cast<unsigned long long>(snapshot_requests),
              static_cast<unsigned long long>(answers.load()),
              static_cast<unsigned long long>(k.snapshots_used));
  for (std::size_t m = 0; m < mode_ticks.size(); ++m)
    std::printf("  %-14s %llu ticks\n", std::string(to_string(static_cast<Mode>(m))).c_str(),
                static_cast<unsigned long long>(mode_ticks[m]));
  EXPECT_EQ(h.last().session_id, 2u);
}

TEST(ControllerFixedMemory, HundredThousandTicksThroughEveryModeWithSnapshotsFromAnotherThread) {
  IMP_SKIP_UNLESS_THREADS_START();
  run_every_mode(Offers::kFromAnotherThread);
}

TEST(ControllerFixedMemory, HundredThousandTicksThroughEveryModeWithSnapshotsBetweenTicks) {
  run_every_mode(Offers::kBetweenTicks);
}

}  // namespace
}  // namespace imp::control
