// Actuator emulation over the Unix-socket CAN backend: the target's own JointBus on one end of a
// socketpair drives the emulated actuators on the other, which drive the MuJoCo joints. Torques
// arrive scaled (direction) and saturated, replies come after the configured latency and carry
// the joint state, frames are lost at the configured rate, a silent actuator is seen by the
// JointBus's feedback-age check (the controller's FAULT condition).
#include "tools/sim/actuators.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::sim {
namespace {

struct Rig {
  bus::UnixCanBus::Pair pair = bus::UnixCanBus::make_socket_pair();
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<bus::JointBus> joints;

  Rig(const Scenario& sc, const bus::JointBusConfig& controller) {
    EXPECT_TRUE(pair.ok()) << pair.error;
    SimulationOptions options;
    options.render = false;
    sim = std::make_unique<Simulation>(sc, options);
    sim->attach_actuator_bus(*pair.b);
    joints = std::make_unique<bus::JointBus>(*pair.a, controller);
  }
  explicit Rig(const Scenario& sc) : Rig(sc, sc.actuators.joint_bus_config()) {}

  // One controller action, then physics steps until `ms` of virtual time passed, polling the
  // JointBus at every step with the virtual clock.
  void run_ms(int ms) {
    for (int i = 0; i < ms; ++i) {
      sim->step();
      (void)joints->poll(sim->now_ns());
    }
  }
};

TEST(ActuatorEmulation, CommandedTorquesArriveScaledAndSaturated) {
  Scenario sc;
  sc.actuators.actuator[1].bus.direction = -1;  // a motor mounted the other way round
  sc.actuators.actuator[1].bus.position_offset_rad = 0.3;
  for (std::size_t j = 0; j < 5; ++j) sc.actuators.actuator[j].bus.torque_limit_nm = j < 3 ? 4.0 : 1.5;
  // The controller believes in larger limits, so the actuator's own saturation shows.
  bus::JointBusConfig controller = sc.actuators.joint_bus_config();
  for (std::size_t j = 0; j < 5; ++j) controller.actuators[j].torque_limit_nm = 6.0;
  Rig rig(sc, controller);
  ASSERT_TRUE(rig.joints->enter_motor_mode().ok());
  rig.run_ms(2);
  const std::vector<double> tau{3.5, -5.0, 1.0, 2.0, -0.75};
  ASSERT_TRUE(rig.joints->send_torques(tau).ok());
  rig.run_ms(1);
  const std::vector<double> expected{3.5, -4.0, 1.0, 1.5, -0.75};
  const double resolution = 2.0 * 18.0 / 4095.0;  // 12-bit torque field over ±18 N·m
  for (std::size_t j = 0; j < 5; ++j) {
    EXPECT_NEAR(rig.sim->world().last_step().tau_nm[j], expected[j], resolution) << "joint " << j;
  }
  EXPECT_EQ(rig.sim->actuators().state(1).commands, 1u);
  EXPECT_TRUE(rig.sim->actuators().state(1).motor_mode);
}

TEST(ActuatorEmulation, NoTorqueBeforeMotorModeOrAfterExit) {
  const Scenario sc;
  Rig rig(sc);
  ASSERT_TRUE(rig.joints->send_torques(std::vector<double>{1.0, 1.0, 1.0, 1.0, 1.0}).ok());
  rig.run_ms(2);
  for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(rig.sim->world().last_step().tau_nm[j], 0.0);
  EXPECT_EQ(rig.sim->actuators().state(0).commands, 0u);
  // The firmware answers even at rest.
  EXPECT_GT(rig.joints->feedback(0).reply_count, 0u);

  ASSERT_TRUE(rig.joints->enter_motor_mode().ok());
  rig.run_ms(1);
  ASSERT_TRUE(rig.joints->send_torques(std::vector<double>{1.0, 1.0, 1.0, 1.0, 1.0}).ok());
  rig.run_ms(1);
  EXPECT_NEAR(rig.sim->world().last_step().tau_nm[0], 1.0, 0.01);
  ASSERT_TRUE(rig.joints->exit_motor_mode().ok());
  rig.run_ms(1);
  EXPECT_EQ(rig.sim->world().last_step().tau_nm[0], 0.0);
}

TEST(ActuatorEmulation, RepliesHonourTheLatency) {
  for (const double latency_s : {0.0, 0.0035, 0.010}) {
    Scenario sc;
    sc.actuators.reply_latency_s = latency_s;
    Rig rig(sc);
    rig.run_ms(2);
    ASSERT_TRUE(rig.joints->enter_motor_mode().ok());
    // The frames arrive at the start of the next step, stamped with its time.
    const std::int64_t due_ns = rig.sim->now_ns() + std::llround(latency_s * 1e9);
    const std::int64_t dt = rig.sim->world().timestep_ns();
    bool seen = false;
    for (int i = 0; i < 15; ++i) {
      rig.sim->step();
      (void)rig.joints->poll(rig.sim->now_ns());
      const std::int64_t step_start = rig.sim->now_ns() - dt;  // when the replies were sent
      if (rig.joints->feedback(0).reply_count > 0 && !seen) {
        seen = true;
        EXPECT_GE(step_start, due_ns) << "reply before its latency, " << latency_s << " s";
        EXPECT_LT(step_start, due_ns + dt) << "reply later than one step after it was due";
      }
    }
    EXPECT_TRUE(seen) << latency_s;
    for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(rig.joints->feedback(j).reply_count, 1u);
  }
}

TEST(ActuatorEmulation, ReplyPositionIsTheStateAtArrival) {
  Scenario sc;
  sc.actuators.reply_latency_s = 0.002;
  sc.actuators.actuator[3].bus.direction = -1;
  sc.actuators.actuator[3].bus.position_offset_rad = -0.2;
  Rig rig(sc);
  rig.run_ms(3);
  ASSERT_TRUE(rig.joints->enter_motor_mode().ok());
  // The frames arrive at the next step's start, i.e. at the current state.
  const std::vector<double> q_arrival(rig.sim->world().joint_positions().begin(),
                                      rig.sim->world().joint_positions().end());
  rig.run_ms(4);
  const double q_res = 25.0 / 65535.0;  // 16-bit position over ±12.5 rad
  for (std::size_t j = 0; j < 5; ++j) {
    ASSERT_EQ(rig.joints->feedback(j).reply_count, 1u) << j;
    EXPECT_NEAR(rig.joints->feedback(j).q_rad, q_arrival[j], q_res) << j;
  }
}

TEST(ActuatorEmulation, FramesAreLostAtTheConfiguredRate) {
  Scenario sc;
  sc.actuators.frame_loss_probability = 0.2;
  sc.actuators.reply_latency_s = 0.0;
  Rig rig(sc);
  ASSERT_TRUE(rig.joints->enter_motor_mode().ok());
  for (int i = 0; i < 400; ++i) {
    (void)rig.joints->send_torques(std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.0});
    rig.run_ms(1);
  }
  rig.run_ms(2);
  double frames = 0.0, lost = 0.0, sent = 0.0, reply_lost = 0.0, received = 0.0;
  for (std::size_t j = 0; j < 5; ++j) {
    const ActuatorState& s = rig.sim->actuators().state(j);
    frames += static_cast<double>(s.frames);
    lost += static_cast<double>(s.frames_lost);
    sent += static_cast<double>(s.replies_sent);
    reply_lost += static_cast<double>(s.replies_lost);
    received += static_cast<double>(rig.joints->feedback(j).reply_count);
  }
  EXPECT_EQ(frames, 5.0 * 401.0);
  const double sd = std::sqrt(0.2 * 0.8 / frames);
  EXPECT_NEAR(lost / frames, 0.2, 4.0 * sd);
  EXPECT_NEAR(reply_lost / (frames - lost), 0.2, 4.0 * std::sqrt(0.16 / (frames - lost)));
  EXPECT_EQ(received, sent);  // every reply sent reached the JointBus
}

TEST(ActuatorEmulation, SilentActuatorIsSeenByTheFeedbackAgeCheck) {
  Scenario sc;
  sc.actuators.actuator[2].silent_from_s = 0.05;
  Rig rig(sc);
  ASSERT_TRUE(rig.joints->enter_motor_mode().ok());
  const std::int64_t limit_ns = 20'000'000;  // a controller's CAN timeout
  bool fault = false;
  std::int64_t fault_at = 0;
  for (int tick = 0; tick < 40; ++tick) {  // 200 Hz controller ticks
    (void)rig.joints->send_torques(std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.0});
    rig.run_ms(5);
    const std::int64_t now = rig.sim->now_ns();
    if (!fault && rig.joints->max_feedback_age_ns(now) > limit_ns) {
      fault = true;
      fault_at = now;
    }
  }
  ASSERT_TRUE(fault);
  EXPECT_GE(fault_at, 50'000'000 + limit_ns);
  EXPECT_LE(fault_at, 50'000'000 + limit_ns + 10'000'000);
  const std::int64_t now = rig.sim->now_ns();
  EXPECT_GT(rig.joints->feedback_age_ns(2, now), 100'000'000);
  for (std::size_t j : {0u, 1u, 3u, 4u}) EXPECT_LE(rig.joints->feedback_age_ns(j, now), 6'000'000);
  EXPECT_GT(rig.sim->actuators().state(2).replies_suppressed, 0u);

  // Silence on command, and revival.
  rig.sim->actuators().set_silent(0, true);
  rig.sim->actuators().set_silent(2, false);
  (void)rig.joints->send_torques(std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.0});
  rig.run_ms(5);
  // Joint 2 stays silent: its scheduled silence still holds.
  EXPECT_GT(rig.joints->feedback_age_ns(2, rig.sim->now_ns()), 100'000'000);
  const std::uint64_t before = rig.joints->feedback(0).reply_count;
  for (int i = 0; i < 3; ++i) {
    (void)rig.joints->send_torques(std::vector<double>{0.0, 0.0, 0.0, 0.0, 0.0});
    rig.run_ms(5);
  }
  EXPECT_EQ(rig.joints->feedback(0).reply_count, before);
}

TEST(ActuatorEmulation, MalformedAndUnknownFramesAreCounted) {
  ActuatorsConfig cfg;
  ActuatorEmulator emu(cfg, 1);
  std::vector<double> q(5, 0.0), qd(5, 0.0);
  proto::CanFrame unknown;
  unknown.can_id = 0x55;
  unknown.len = 8;
  emu.on_frame(unknown, 0, q, qd);
  EXPECT_EQ(emu.counters().frames_unknown, 1u);
  proto::CanFrame short_frame;
  short_frame.can_id = 1;
  short_frame.len = 3;
  emu.on_frame(short_frame, 0, q, qd);
  EXPECT_EQ(emu.counters().frames_malformed, 1u);
  std::deque<proto::CanFrame> out;
  EXPECT_EQ(emu.take_due_replies(1'000'000'000, out), 0u);
}

TEST(ActuatorEmulation, PeerCloseEndsTheStepping) {
  const Scenario sc;
  Rig rig(sc);
  EXPECT_TRUE(rig.sim->step());
  rig.pair.a->close();
  bool open = true;
  for (int i = 0; i < 3 && open; ++i) open = rig.sim->step();
  EXPECT_FALSE(open);
}

}  // namespace
}  // namespace imp::sim
