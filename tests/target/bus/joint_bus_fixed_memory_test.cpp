// The per-tick path of the joint bus allocates nothing and takes no lock: send_torques, the
// actuator emulation answering, poll and the feedback queries, 10 000 ticks under the guard.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>

#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/target/bus/fake_actuator.hpp"

namespace imp::bus {
namespace {

TEST(JointBusFixedMemory, TicksOfSendAndPollAllocateNothingAndTakeNoLock) {
  JointBusConfig config;
  config.joint_count = 5;
  auto pair = UnixCanBus::make_socket_pair();
  ASSERT_TRUE(pair.ok()) << pair.error;
  JointBus joints(*pair.a, config);
  test::FakeActuators actuators(*pair.b, config);
  std::array<double, 5> tau{0.1, -0.2, 0.3, -0.4, 0.5};

  constexpr int kTicks = 10'000;
  std::uint64_t replies = 0;
  std::int64_t oldest_ns = 0;
  imp::test::GuardCounts counts;
  {
    imp::test::AllocationGuard guard;
    for (int tick = 0; tick < kTicks; ++tick) {
      const std::int64_t now_ns = static_cast<std::int64_t>(tick) * 5'000'000;
      tau[0] = 0.001 * tick;
      const SendResult sent = joints.send_torques(tau);
      if (!sent.ok()) break;
      (void)actuators.serve();
      const PollResult polled = joints.poll(now_ns);
      replies += polled.replies;
      if (tick % 100 == 0) (void)joints.send_damping(0.5);
      oldest_ns = std::max(oldest_ns, joints.max_feedback_age_ns(now_ns));
    }
    counts = guard.counts();
  }
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.frees, 0u);
  EXPECT_EQ(counts.locks, 0u);
  // The loop really ran: every tick's five replies came back within the tick.
  EXPECT_GE(replies, 5u * kTicks);
  EXPECT_EQ(oldest_ns, 0);
  EXPECT_EQ(joints.counters().commands_sent, 5u * (kTicks + kTicks / 100));
}

}  // namespace
}  // namespace imp::bus
