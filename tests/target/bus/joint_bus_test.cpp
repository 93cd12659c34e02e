#include "target/bus/joint_bus.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <vector>

#include "shared/config/config.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "tests/support/concurrency_probe.hpp"
#include "tests/target/bus/fake_actuator.hpp"
#include "tests/target/bus/temp_dir.hpp"

namespace imp::bus {
namespace {

namespace mit = proto::mit;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::int64_t kTickNs = 5'000'000;

double t_step(const mit::ActuatorScaling& s) {
  return mit::step(s.t_min_nm, s.t_max_nm, mit::kTorqueBits);
}

JointBusConfig three_joints() {
  JointBusConfig c;
  c.joint_count = 3;
  c.actuators[0].id = 1;
  c.actuators[1].id = 2;
  c.actuators[1].direction = -1;
  c.actuators[1].position_offset_rad = 0.25;
  c.actuators[2].id = 7;
  c.actuators[2].reply_can_id = 0x7;  // a firmware that answers on its own id
  c.actuators[2].torque_limit_nm = 2.0;
  c.actuators[2].scaling.t_min_nm = -4.0;
  c.actuators[2].scaling.t_max_nm = 4.0;
  return c;
}

// A JointBus on one end of a socketpair and fake actuators on the other.
struct Rig {
  explicit Rig(const JointBusConfig& config = three_joints())
      : pair(UnixCanBus::make_socket_pair()), joints(*pair.a, config), actuators(*pair.b, config) {}
  UnixCanBus::Pair pair;
  JointBus joints;
  test::FakeActuators actuators;
};

TEST(JointBusConfig, DefaultsAreValidAndFiveJointsWithIdsOneToFive) {
  const JointBusConfig c;
  EXPECT_EQ(validate(c), "");
  EXPECT_EQ(c.joint_count, 5u);
  for (std::size_t j = 0; j < proto::kMaxJoints; ++j) {
    EXPECT_EQ(c.actuators[j].id, static_cast<std::int64_t>(j + 1));
  }
  EXPECT_EQ(reply_can_ids(c), std::vector<std::uint32_t>{0});
  EXPECT_EQ(reply_can_ids(three_joints()), (std::vector<std::uint32_t>{0, 7}));
}

TEST(JointBusConfig, ValidateNamesTheJointAndTheProblem) {
  JointBusConfig c = three_joints();
  c.actuators[2].id = 2;
  EXPECT_NE(validate(c).find("actuator[2]: id 2 is also the id of actuator[1]"), std::string::npos)
      << validate(c);
  c = three_joints();
  c.actuators[0].reply_can_id = 2;
  EXPECT_NE(validate(c).find("actuator[0]: reply_can_id 2 is the command id of actuator[1]"),
            std::string::npos)
      << validate(c);
  c = three_joints();
  c.actuators[1].direction = 0;
  EXPECT_NE(validate(c).find("actuator[1]: direction 0"), std::string::npos) << validate(c);
  c = three_joints();
  c.actuators[2].torque_limit_nm = 5.0;
  EXPECT_NE(validate(c).find("actuator[2]: torque_limit 5"), std::string::npos) << validate(c);
  c = three_joints();
  c.actuators[0].scaling.kp_min_nm_rad = 1.0;
  EXPECT_NE(validate(c).find("actuator[0]: scaling: kp min must be 0"), std::string::npos)
      << validate(c);
  c = three_joints();
  c.joint_count = 0;
  EXPECT_NE(validate(c).find("joint count 0"), std::string::npos);
  c = three_joints();
  c.actuators[0].id = 300;
  EXPECT_NE(validate(c).find("id 300 is outside 1..255"), std::string::npos);
  auto pair = UnixCanBus::make_socket_pair();
  c = three_joints();
  c.actuators[1].id = 1;
  EXPECT_THROW(JointBus(*pair.a, c), std::invalid_argument);
}

JointBusConfig load(std::string_view text) {
  JointBusConfig c;
  config::load_string(text, "bus.toml", [&](config::Section& s) { bind(s, c); });
  return c;
}

std::string load_error(std::string_view text) {
  try {
    (void)load(text);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(JointBusConfig, ReadsActuatorsFromTomlWithDefaultsForMissingKeys) {
  const JointBusConfig c = load(R"(
max_frames_per_poll = 32
[[actuator]]
id = 11
direction = -1
position_offset = 0.5
torque_limit = 3.0
[actuator.scaling]
t_min = -12.0
t_max = 12.0
[[actuator]]
id = 12
)");
  EXPECT_EQ(c.joint_count, 2u);
  EXPECT_EQ(c.max_frames_per_poll, 32);
  EXPECT_EQ(c.actuators[0].id, 11);
  EXPECT_EQ(c.actuators[0].direction, -1);
  EXPECT_EQ(c.actuators[0].position_offset_rad, 0.5);
  EXPECT_EQ(c.actuators[0].scaling.t_max_nm, 12.0);
  EXPECT_EQ(c.actuators[0].scaling.p_max_rad, 12.5);
  EXPECT_EQ(c.actuators[1].id, 12);
  EXPECT_EQ(c.actuators[1].reply_can_id, 0);
  EXPECT_EQ(validate(c), "");
}

TEST(JointBusConfig, RejectsBadFilesWithTheKeyAndValue) {
  EXPECT_NE(load_error("[[actuator]]\nid = 1\n[[actuator]]\nid = 1\n").find("also the id"),
            std::string::npos);
  EXPECT_NE(load_error("[[actuator]]\ndirection = 0\n").find("direction"), std::string::npos);
  EXPECT_NE(load_error("[[actuator]]\ntorque_limit = 30.0\n").find("torque_limit"),
            std::string::npos);
  EXPECT_NE(load_error("[[actuator]]\n[actuator.scaling]\nkp_min = 2.0\n").find("kp_min"),
            std::string::npos);
  EXPECT_NE(load_error("[[actuator]]\nid = 256\n").find("256"), std::string::npos);
  EXPECT_NE(load_error("[[actuator]]\nspeed = 3\n").find("unknown key"), std::string::npos);
}

TEST(JointBusConfig, WritingAndReadingBackGivesTheSameConfiguration) {
  JointBusConfig c = three_joints();
  c.max_frames_per_poll = 17;
  c.actuators[1].scaling.v_max_rad_s = 45.0;
  const std::string text = config::to_toml([&](config::Section& s) { bind(s, c); });
  const JointBusConfig back = load(text);
  EXPECT_EQ(back.joint_count, 3u);
  EXPECT_EQ(back.max_frames_per_poll, 17);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(back.actuators[j].id, c.actuators[j].id) << j;
    EXPECT_EQ(back.actuators[j].reply_can_id, c.actuators[j].reply_can_id) << j;
    EXPECT_EQ(back.actuators[j].direction, c.actuators[j].direction) << j;
    EXPECT_EQ(back.actuators[j].position_offset_rad, c.actuators[j].position_offset_rad) << j;
    EXPECT_EQ(back.actuators[j].torque_limit_nm, c.actuators[j].torque_limit_nm) << j;
    EXPECT_EQ(back.actuators[j].scaling.t_min_nm, c.actuators[j].scaling.t_min_nm) << j;
    EXPECT_EQ(back.actuators[j].scaling.v_max_rad_s, c.actuators[j].scaling.v_max_rad_s) << j;
  }
}

TEST(JointBus, TorquesArriveAsPureTorqueFramesWithDirectionApplied) {
  Rig rig;
  const std::array<double, 3> tau{1.5, 0.75, -1.25};
  const SendResult r = rig.joints.send_torques(tau);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.queued, 3);
  EXPECT_EQ(r.saturated_mask, 0);
  EXPECT_EQ(rig.actuators.serve(), 3u);
  const double expected_motor[] = {1.5, -0.75, -1.25};  // joint 1 is mounted reversed
  for (std::size_t j = 0; j < 3; ++j) {
    const auto& m = rig.actuators.motor(j);
    EXPECT_EQ(m.commands, 1u) << j;
    EXPECT_NEAR(m.last_command.t_nm, expected_motor[j], 0.5 * t_step(m.scaling) + 1e-12) << j;
    EXPECT_EQ(m.last_command.kp_nm_rad, 0.0) << j;
    EXPECT_EQ(m.last_command.kd_nm_s_rad, 0.0) << j;
  }
  // Joint 2 has a ±4 Nm range: its torque resolution is 8/4095 Nm.
  EXPECT_EQ(rig.actuators.motor(2).last_counts.t, mit::to_counts(-1.25, -4.0, 4.0, 12));
}

TEST(JointBus, TorquesBeyondTheLimitAreClampedAndFlagged) {
  Rig rig;
  const std::array<double, 3> tau{50.0, -6.0, 2.5};
  const SendResult r = rig.joints.send_torques(tau);
  EXPECT_EQ(r.queued, 3);
  EXPECT_EQ(r.saturated_mask, 0b101) << "joint 1 is exactly at its 6 Nm limit";
  ASSERT_EQ(rig.actuators.serve(), 3u);
  EXPECT_NEAR(rig.actuators.motor(0).last_command.t_nm, 6.0, 0.5 * t_step({}) + 1e-12);
  EXPECT_NEAR(rig.actuators.motor(1).last_command.t_nm, 6.0, 0.5 * t_step({}) + 1e-12);
  EXPECT_NEAR(rig.actuators.motor(2).last_command.t_nm, 2.0,
              0.5 * t_step(rig.actuators.motor(2).scaling) + 1e-12);
  EXPECT_EQ(rig.joints.counters().commands_saturated, 2u);
}

TEST(JointBus, ANanTorqueSendsThatJointTheZeroTorqueZeroGainFrame) {
  Rig rig;
  const std::array<double, 3> tau{1.0, kNaN, -1.0};
  const SendResult r = rig.joints.send_torques(tau);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.non_finite_mask, 0b010);
  EXPECT_EQ(r.queued, 3);
  ASSERT_EQ(rig.actuators.serve(), 3u);
  const auto& m = rig.actuators.motor(1);
  EXPECT_EQ(m.last_command.kp_nm_rad, 0.0);
  EXPECT_EQ(m.last_command.kd_nm_s_rad, 0.0);
  EXPECT_LE(std::abs(m.last_command.t_nm), 0.5 * t_step(m.scaling) + 1e-12);
  EXPECT_NEAR(rig.actuators.motor(0).last_command.t_nm, 1.0, 0.5 * t_step({}) + 1e-12);
  EXPECT_EQ(rig.joints.counters().commands_non_finite, 1u);
}

TEST(JointBus, AWrongNumberOfTorquesSendsNothing) {
  Rig rig;
  const std::array<double, 2> tau{1.0, 2.0};
  const SendResult r = rig.joints.send_torques(tau);
  EXPECT_TRUE(r.wrong_size);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.queued, 0);
  EXPECT_EQ(rig.actuators.serve(), 0u);
}

TEST(JointBus, DampingFramesCarryOnlyKd) {
  Rig rig;
  const SendResult r = rig.joints.send_damping(1.2);
  EXPECT_TRUE(r.ok());
  ASSERT_EQ(rig.actuators.serve(), 3u);
  for (std::size_t j = 0; j < 3; ++j) {
    const auto& m = rig.actuators.motor(j);
    const double kd_step = mit::step(0.0, m.scaling.kd_max_nm_s_rad, mit::kGainBits);
    EXPECT_NEAR(m.last_command.kd_nm_s_rad, 1.2, 0.5 * kd_step + 1e-12) << j;
    EXPECT_EQ(m.last_command.kp_nm_rad, 0.0) << j;
    EXPECT_LE(std::abs(m.last_command.t_nm), 0.5 * t_step(m.scaling) + 1e-12) << j;
    EXPECT_LE(std::abs(m.last_command.v_rad_s),
              0.5 * mit::step(m.scaling.v_min_rad_s, m.scaling.v_max_rad_s, 12) + 1e-12)
        << j;
  }
  const SendResult too_much = rig.joints.send_damping(50.0);
  EXPECT_EQ(too_much.saturated_mask, 0b111);
  const SendResult nan = rig.joints.send_damping(kNaN);
  EXPECT_EQ(nan.non_finite_mask, 0b111);
  ASSERT_EQ(rig.actuators.serve(), 6u);
  EXPECT_EQ(rig.actuators.motor(0).last_command.kd_nm_s_rad, 0.0);
}

TEST(JointBus, SpecialFramesReachEveryActuator) {
  Rig rig;
  EXPECT_TRUE(rig.joints.enter_motor_mode().ok());
  EXPECT_TRUE(rig.joints.set_zero().ok());
  EXPECT_TRUE(rig.joints.exit_motor_mode().ok());
  ASSERT_EQ(rig.actuators.serve(), 9u);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(rig.actuators.motor(j).enter_motor_mode, 1u) << j;
    EXPECT_EQ(rig.actuators.motor(j).set_zero, 1u) << j;
    EXPECT_EQ(rig.actuators.motor(j).exit_motor_mode, 1u) << j;
    EXPECT_EQ(rig.actuators.motor(j).commands, 0u) << j;
  }
}

TEST(JointBus, RepliesUpdateTheJointFeedbackThroughDirectionAndOffset) {
  Rig rig;
  rig.actuators.motor(0).q_rad = 0.5;
  rig.actuators.motor(0).qd_rad_s = -2.0;
  rig.actuators.motor(1).q_rad = 1.0;
  rig.actuators.motor(1).qd_rad_s = 3.0;
  rig.actuators.motor(2).q_rad = -0.3;
  const std::array<double, 3> tau{1.0, 2.0, -1.5};
  (void)rig.joints.send_torques(tau);
  ASSERT_EQ(rig.actuators.serve(), 3u);
  const std::int64_t now = 1'000'000'000;
  const PollResult p = rig.joints.poll(now);
  EXPECT_TRUE(p.ok());
  EXPECT_EQ(p.replies, 3);
  EXPECT_EQ(p.unknown, 0);
  const double p_q = mit::step(-12.5, 12.5, 16);
  const double v_q = mit::step(-65.0, 65.0, 12);
  const JointFeedback& f0 = rig.joints.feedback(0);
  EXPECT_NEAR(f0.q_rad, 0.5, 0.5 * p_q + 1e-12);
  EXPECT_NEAR(f0.qd_rad_s, -2.0, 0.5 * v_q + 1e-12);
  EXPECT_NEAR(f0.tau_nm, 1.0, t_step({}) + 1e-12);
  const JointFeedback& f1 = rig.joints.feedback(1);  // reversed, offset 0.25 rad
  EXPECT_NEAR(f1.q_rad, -1.0 + 0.25, 0.5 * p_q + 1e-12);
  EXPECT_NEAR(f1.qd_rad_s, -3.0, 0.5 * v_q + 1e-12);
  EXPECT_NEAR(f1.tau_nm, 2.0, t_step({}) + 1e-12);
  const JointFeedback& f2 = rig.joints.feedback(2);  // replies on its own id 7
  EXPECT_NEAR(f2.q_rad, -0.3, 0.5 * p_q + 1e-12);
  EXPECT_NEAR(f2.tau_nm, -1.5, t_step(rig.actuators.motor(2).scaling) + 1e-12);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(rig.joints.feedback(j).reply_count, 1u) << j;
    EXPECT_EQ(rig.joints.feedback(j).last_reply_ns, now) << j;
    EXPECT_EQ(rig.joints.feedback_age_ns(j, now), 0) << j;
  }
}

TEST(JointBus, SilenceMakesTheFeedbackAgeGrowTickByTick) {
  Rig rig;
  const std::array<double, 3> tau{0.0, 0.0, 0.0};
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_EQ(rig.joints.feedback_age_ns(j, 0), JointBus::kNeverNs) << "no reply yet";
  }
  std::int64_t now = 0;
  (void)rig.joints.send_torques(tau);
  rig.actuators.serve();
  (void)rig.joints.poll(now);
  EXPECT_EQ(rig.joints.max_feedback_age_ns(now), 0);

  rig.actuators.motor(1).silent = true;  // joint 1's actuator stops answering
  for (int tick = 1; tick <= 10; ++tick) {
    now += kTickNs;
    (void)rig.joints.send_torques(tau);
    rig.actuators.serve();
    const PollResult p = rig.joints.poll(now);
    EXPECT_EQ(p.replies, 2) << tick;
    EXPECT_EQ(rig.joints.feedback_age_ns(0, now), 0) << tick;
    EXPECT_EQ(rig.joints.feedback_age_ns(1, now), tick * kTickNs) << tick;
    EXPECT_EQ(rig.joints.max_feedback_age_ns(now), tick * kTickNs) << tick;
  }
  EXPECT_EQ(rig.joints.feedback(1).reply_count, 1u);
  EXPECT_EQ(rig.joints.feedback(0).reply_count, 11u);
  // Answering again resets the age.
  rig.actuators.motor(1).silent = false;
  now += kTickNs;
  (void)rig.joints.send_torques(tau);
  rig.actuators.serve();
  (void)rig.joints.poll(now);
  EXPECT_EQ(rig.joints.max_feedback_age_ns(now), 0);
  EXPECT_EQ(rig.joints.feedback_age_ns(1, now - kTickNs), 0) << "a clock going back is age 0";
}

TEST(JointBus, FramesFromUnknownActuatorsAndBrokenRepliesAreCountedNotApplied) {
  Rig rig;
  const std::array<std::uint8_t, 6> from_motor_9{9, 0x80, 0, 0x80, 0x08, 0};
  ASSERT_EQ(rig.pair.b->send(proto::make_standard_frame(0, from_motor_9)), BusStatus::kOk);
  const std::array<std::uint8_t, 4> short_reply{1, 0x80, 0, 0x80};
  ASSERT_EQ(rig.pair.b->send(proto::make_standard_frame(0, short_reply)), BusStatus::kOk);
  ASSERT_EQ(rig.pair.b->send(proto::make_standard_frame(0x123, from_motor_9)), BusStatus::kOk);
  const PollResult p = rig.joints.poll(10);
  EXPECT_EQ(p.frames, 3);
  EXPECT_EQ(p.replies, 0);
  EXPECT_EQ(p.unknown, 2);
  EXPECT_EQ(p.malformed, 1);
  EXPECT_FALSE(p.ok());
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_EQ(rig.joints.feedback(j).reply_count, 0u);
  EXPECT_EQ(rig.joints.counters().replies_unknown, 2u);
  EXPECT_EQ(rig.joints.counters().replies_malformed, 1u);
}

TEST(JointBus, PollStopsAtItsFrameBudgetAndReportsIt) {
  JointBusConfig c = three_joints();
  c.max_frames_per_poll = 4;
  Rig rig(c);
  const std::array<double, 3> tau{0.0, 0.0, 0.0};
  (void)rig.joints.send_torques(tau);
  (void)rig.joints.send_torques(tau);
  ASSERT_EQ(rig.actuators.serve(), 6u);
  const PollResult first = rig.joints.poll(0);
  EXPECT_EQ(first.frames, 4);
  EXPECT_TRUE(first.limit_reached);
  const PollResult second = rig.joints.poll(1);
  EXPECT_EQ(second.frames, 2);
  EXPECT_FALSE(second.limit_reached);
  EXPECT_EQ(second.bus, BusStatus::kEmpty);
}

TEST(JointBus, ABusThatCannotTakeMoreFramesDropsAndCountsThemWithoutBlocking) {
  Rig rig;  // nobody serves the actuator end: its receive buffer fills
  const std::array<double, 3> tau{0.1, 0.2, 0.3};
  SendResult r;
  int ticks = 0;
  for (; ticks < 1'000'000; ++ticks) {
    r = rig.joints.send_torques(tau);
    if (r.dropped > 0) break;
  }
  ASSERT_GT(r.dropped, 0) << "the socket buffer never filled";
  EXPECT_EQ(r.bus, BusStatus::kWouldBlock);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(rig.joints.counters().commands_dropped, r.dropped);
  EXPECT_EQ(rig.joints.bus().counters().tx_would_block, r.dropped);
  EXPECT_EQ(rig.joints.counters().commands_sent, 3u * static_cast<std::uint64_t>(ticks) + r.queued);
}

TEST(JointBus, ErrorFramesAreSkippedByPollAndCountedOnTheBus) {
  Rig rig;
  proto::CanFrame bus_off;
  bus_off.can_id = proto::kCanErrFlag | proto::can_error::kBusOff;
  bus_off.len = 8;
  ASSERT_EQ(rig.pair.b->send(bus_off), BusStatus::kOk);
  const std::array<double, 3> tau{0.0, 0.0, 0.0};
  (void)rig.joints.send_torques(tau);
  rig.actuators.serve();
  const PollResult p = rig.joints.poll(0);
  EXPECT_EQ(p.error_frames, 1);
  EXPECT_EQ(p.replies, 3);
  EXPECT_EQ(rig.joints.bus().counters().bus_off_events, 1u);
}

TEST(JointBus, APeerThatHangsUpIsReportedAsClosed) {
  Rig rig;
  rig.pair.b.reset();
  const PollResult p = rig.joints.poll(0);
  EXPECT_EQ(p.bus, BusStatus::kClosed);
  EXPECT_FALSE(p.ok());
  const std::array<double, 3> tau{0.0, 0.0, 0.0};
  const SendResult s = rig.joints.send_torques(tau);
  EXPECT_EQ(s.bus, BusStatus::kClosed);
  EXPECT_EQ(s.dropped, 3);
}

TEST(JointBus, DrivesActuatorsEmulatedInAnotherProcess) {
  IMP_SKIP_UNLESS_FORKED_CHILDREN_RUN();
  const test::TempDir dir;
  const std::string path = dir.file("joints.sock");
  auto listener = UnixCanListener::listen(path);
  ASSERT_TRUE(listener.ok()) << listener.error;
  const JointBusConfig config = three_joints();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    auto bus = UnixCanBus::connect(path);
    if (!bus.ok()) ::_exit(2);
    test::FakeActuators actuators(*bus.bus, config);
    for (std::size_t j = 0; j < 3; ++j)
      actuators.motor(j).q_rad = 0.1 * static_cast<double>(j);
    while (actuators.last_status() != BusStatus::kClosed) {
      struct pollfd p {
        bus.bus->fd(), POLLIN, 0
      };
      if (::poll(&p, 1, 5000) <= 0) ::_exit(3);
      actuators.serve();
    }
    ::_exit(actuators.motor(2).commands == 20 ? 0 : 4);
  }
  auto accepted = listener.bus->accept(5000);
  ASSERT_TRUE(accepted.ok()) << accepted.error;
  JointBus joints(*accepted.bus, config);
  const std::array<double, 3> tau{0.5, -0.5, 1.0};
  std::int64_t now = 0;
  for (int tick = 0; tick < 20; ++tick) {
    ASSERT_TRUE(joints.send_torques(tau).ok());
    // Wait for the three replies (outside a real loop, which would not wait).
    for (int tries = 0; tries < 500 && joints.feedback(2).reply_count < std::uint64_t(tick + 1);
         ++tries) {
      struct pollfd p {
        accepted.bus->fd(), POLLIN, 0
      };
      (void)::poll(&p, 1, 10);
      (void)joints.poll(now);
    }
    now += kTickNs;
  }
  for (std::size_t j = 0; j < 3; ++j)
    EXPECT_EQ(joints.feedback(j).reply_count, 20u) << j;
  EXPECT_NEAR(joints.feedback(2).q_rad, 0.2, 1e-3);
  EXPECT_NEAR(joints.feedback(2).tau_nm, 1.0, t_step(config.actuators[2].scaling));
  accepted.bus->close();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "2: connect, 3: timeout, 4: command count";
}

}  // namespace
}  // namespace imp::bus
