// The controller's snapshot handoff under two threads (tsan label: tools/test runs it under
// ThreadSanitizer): a producer offers snapshots as fast as it can while the control thread
// ticks. Each snapshot is the patch lifted by a height that is a function of its sequence
// number, so a torn or mixed snapshot would plan a point whose height does not match the
// sequence the telemetry reports.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <thread>

#include "tests/target/control/controller_harness.hpp"

namespace imp::control {
namespace {

double lift_m(std::uint64_t seq) {
  return 1e-4 * static_cast<double>(seq % 97);
}

TEST(ControllerHandoff, SnapshotsFromAnotherThreadAreNeverTorn) {
  ControllerConfig config;
  config.modes.stale_after_s = 1e3;  // the virtual clock runs faster than the producer
  config.modes.hold_after_s = 2e3;
  config.extrapolate_max_s = 0.0;  // plan on each snapshot as offered: its height is the check
  test::ControllerHarness h(config);
  h.patch = test::make_sphere_cap_patch(0.10, 0.03, 0.006, test::kBalloonCenter);
  h.patch->topology.session_id = 1;
  h.offer_topology();
  const auto base = std::make_unique<geo::PatchState>(h.patch->state);
  std::atomic<std::int64_t> now{h.now_ns};
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> offered{0};
  std::thread producer([&] {
    auto state = std::make_unique<geo::PatchState>(*base);
    std::uint64_t seq = 0;
    while (!done.load(std::memory_order_acquire)) {
      ++seq;
      for (std::uint32_t v = 0; v < state->vertex_count; ++v)
        state->position[v].z() = base->position[v].z() + lift_m(seq);
      if (h.controller->offer_snapshot(*state, now.load(), seq, 1) == OfferStatus::kOk)
        offered.fetch_add(1, std::memory_order_relaxed);
      (void)h.controller->producer_counters();
      (void)h.controller->mode();
    }
  });
  // The hover task plans over the seed vertex at the hold offset along its normal.
  const geo::Vec3 seed = base->position[h.patch->topology.seed_vertex];
  const geo::Vec3 n = base->normal[h.patch->topology.seed_vertex];
  const double offset = ModeConfig{}.hold_offset_m;
  std::uint64_t checked = 0, mismatched = 0, last_seq = 0, distinct = 0;
  Telemetry t;
  for (int i = 0; i < 20000; ++i) {
    now.store(h.now_ns);
    h.tick();
    while (h.controller->pop_telemetry(t)) {
      if (t.mode != Mode::kTracking && t.mode != Mode::kStale) continue;
      const geo::Vec3 expected = seed + geo::Vec3(0, 0, lift_m(t.snapshot_sequence)) + offset * n;
      ++checked;
      if ((t.planned_position_m - expected).norm() > 1e-9) ++mismatched;
      if (t.snapshot_sequence != last_seq) ++distinct;
      last_seq = t.snapshot_sequence;
    }
  }
  done.store(true, std::memory_order_release);
  producer.join();
  EXPECT_GT(checked, 10000u);
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(distinct, 100u);  // many different snapshots were actually taken
  EXPECT_GT(offered.load(), distinct);
}

}  // namespace
}  // namespace imp::control
