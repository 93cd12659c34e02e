// An in-test emulator of MIT-frame actuators on the far end of a fake bus.
//
// It reads every pending frame, decodes commands with each actuator's scaling, remembers the
// last one, and answers each frame the way the mini-cheetah firmware does: a 6-byte reply on the
// actuator's reply id carrying its state (position and velocity set by the test) and the torque
// its impedance law produces, τ = kp·(p − q) + kd·(v − q̇) + t. A silent actuator reads but never
// answers (a dead actuator or a broken wire). Allocation-free, so it may run inside an
// allocation guard.
#pragma once

#include <array>
#include <cstdint>

#include "protocol/can/mit_frame.hpp"
#include "target/bus/can_bus.hpp"
#include "target/bus/joint_bus.hpp"

namespace imp::test {

class FakeActuators {
 public:
  struct Motor {
    std::uint8_t id = 0;
    std::uint32_t reply_can_id = 0;
    proto::mit::ActuatorScaling scaling;
    bool silent = false;
    // State reported in replies (motor side).
    double q_rad = 0.0;
    double qd_rad_s = 0.0;
    // What it received.
    proto::mit::Command last_command;
    proto::mit::CommandCounts last_counts;
    std::uint64_t commands = 0;
    std::uint64_t enter_motor_mode = 0;
    std::uint64_t exit_motor_mode = 0;
    std::uint64_t set_zero = 0;
    std::uint64_t replies = 0;
  };

  FakeActuators(bus::CanBus& bus, const bus::JointBusConfig& config) : bus_(bus) {
    count_ = config.joint_count;
    for (std::size_t j = 0; j < count_; ++j) {
      motors_[j].id = static_cast<std::uint8_t>(config.actuators[j].id);
      motors_[j].reply_can_id = static_cast<std::uint32_t>(config.actuators[j].reply_can_id);
      motors_[j].scaling = config.actuators[j].scaling;
    }
  }

  /// Reads every pending frame and answers it; returns the number of frames read.
  std::size_t serve() {
    std::size_t n = 0;
    proto::CanFrame frame;
    while (true) {
      const bus::BusStatus st = bus_.receive(frame);
      if (st != bus::BusStatus::kOk) {
        last_status_ = st;
        break;
      }
      ++n;
      Motor* m = find(frame.id());
      if (m == nullptr) {
        ++unknown_;
        continue;
      }
      if (const auto special = proto::mit::special_command_of(frame)) {
        switch (*special) {
          case proto::mit::SpecialCommand::kEnterMotorMode:
            ++m->enter_motor_mode;
            break;
          case proto::mit::SpecialCommand::kExitMotorMode:
            ++m->exit_motor_mode;
            break;
          case proto::mit::SpecialCommand::kSetZero:
            ++m->set_zero;
            m->q_rad = 0.0;
            break;
        }
      } else if (frame.len == proto::mit::kCommandLength) {
        m->last_counts =
            proto::mit::unpack_command(std::span<const std::uint8_t, 8>(frame.data.data(), 8));
        m->last_command = proto::mit::command_from_counts(m->last_counts, m->scaling);
        ++m->commands;
      } else {
        ++malformed_;
        continue;
      }
      if (m->silent) continue;
      const proto::mit::Command& c = m->last_command;
      const double tau =
          c.kp_nm_rad * (c.p_rad - m->q_rad) + c.kd_nm_s_rad * (c.v_rad_s - m->qd_rad_s) + c.t_nm;
      proto::CanFrame reply;
      (void)proto::mit::encode_reply_frame(m->reply_can_id, {m->id, m->q_rad, m->qd_rad_s, tau},
                                           m->scaling, reply);
      if (bus_.send(reply) == bus::BusStatus::kOk) ++m->replies;
    }
    return n;
  }

  Motor& motor(std::size_t j) { return motors_[j]; }
  [[nodiscard]] std::uint64_t unknown() const { return unknown_; }
  [[nodiscard]] std::uint64_t malformed() const { return malformed_; }
  [[nodiscard]] bus::BusStatus last_status() const { return last_status_; }

 private:
  Motor* find(std::uint32_t can_id) {
    for (std::size_t j = 0; j < count_; ++j) {
      if (motors_[j].id == can_id) return &motors_[j];
    }
    return nullptr;
  }

  bus::CanBus& bus_;
  std::size_t count_ = 0;
  std::array<Motor, proto::kMaxJoints> motors_{};
  std::uint64_t unknown_ = 0;
  std::uint64_t malformed_ = 0;
  bus::BusStatus last_status_ = bus::BusStatus::kEmpty;
};

}  // namespace imp::test
