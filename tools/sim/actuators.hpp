// Actuator emulation: N MIT mini-cheetah-protocol actuators on the far end of a CAN bus, driving
// the simulated joints. The controller under test runs its board code (JointBus over a CanBus)
// unchanged; this side decodes its frames and answers as the firmware does:
//   - special frames: FC enters motor mode, FD exits it (output torque 0), FE makes the present
//     position the motor's zero; a frame addressed to an actuator is answered in any mode;
//   - a command in motor mode sets (p, v, kp, kd, τ_ff) until the next one; the motor then
//     produces, at every physics step, τ_m = kp(p − q_m) + kd(v − q̇_m) + τ_ff saturated at
//     ±torque_limit (motor side);
//   - each frame is answered after reply_latency_s with (q_m, q̇_m, τ_m) sampled when the frame
//     arrived, on the actuator's reply_can_id with its motor id in data[0];
//   - frames and replies are lost with frame_loss_probability; an actuator goes silent (stops
//     replying, keeps executing) from silent_from_s or on set_silent().
// Joint vs motor side, as the JointBus defines it: q_joint = direction·q_motor + position_offset,
// τ_joint = direction·τ_motor (q_motor counted from the last FE zero).
//
// Time is the caller's (virtual in stepped runs, wall clock since start in real-time runs), in
// ns. Not thread-safe: one thread calls everything (the real-time runner serialises).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <span>

#include "protocol/can/can_frame.hpp"
#include "protocol/can/mit_frame.hpp"
#include "target/bus/can_bus.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::sim {

/// The observable state of one emulated actuator.
struct ActuatorState {
  bool motor_mode = false;
  bool silent = false;
  bool has_command = false;
  proto::mit::Command command;     ///< last decoded command (motor side)
  double zero_motor_rad = 0.0;     ///< raw motor position of the last FE zero
  std::uint64_t frames = 0;        ///< frames addressed to it that arrived (lost ones included)
  std::uint64_t commands = 0;      ///< commands applied
  std::uint64_t specials = 0;      ///< special frames handled
  std::uint64_t replies_sent = 0;
  std::uint64_t frames_lost = 0;   ///< incoming frames dropped by the loss model
  std::uint64_t replies_lost = 0;  ///< replies dropped by the loss model
  std::uint64_t replies_suppressed = 0;  ///< replies not sent because silent
};

struct EmulatorCounters {
  std::uint64_t frames_unknown = 0;    ///< frames for no configured motor id
  std::uint64_t frames_malformed = 0;  ///< wrong length or not a standard data frame
};

class ActuatorEmulator {
 public:
  /// Configuration time; `seed` drives the loss model. Throws std::invalid_argument if the
  /// actuator configuration is unusable (bus::validate's text).
  ActuatorEmulator(const ActuatorsConfig& config, std::uint64_t seed);

  [[nodiscard]] std::size_t joint_count() const { return count_; }

  /// A frame from the controller arrived at now_ns; (q, q̇) is the joint state then.
  void on_frame(const proto::CanFrame& frame, std::int64_t now_ns,
                std::span<const double> q_rad, std::span<const double> qd_rad_s);

  /// The joint torques the actuators produce at joint state (q, q̇) [N·m], saturated.
  void joint_torques(std::span<const double> q_rad, std::span<const double> qd_rad_s,
                     std::span<double> tau_nm) const;

  /// Moves the replies due at now_ns (time ≥ arrival + latency) to `out`; returns how many.
  std::size_t take_due_replies(std::int64_t now_ns, std::deque<proto::CanFrame>& out);
  /// Time of the next pending reply, or INT64_MAX.
  [[nodiscard]] std::int64_t next_reply_due_ns() const;

  /// Silences (or revives) one actuator's replies from now on.
  void set_silent(std::size_t joint, bool silent);

  [[nodiscard]] const ActuatorState& state(std::size_t joint) const { return state_[joint]; }
  [[nodiscard]] const EmulatorCounters& counters() const { return counters_; }
  [[nodiscard]] const EmulatedActuator& config(std::size_t joint) const {
    return config_.actuator[joint];
  }

 private:
  struct Pending {
    std::int64_t due_ns;
    proto::CanFrame frame;
  };
  [[nodiscard]] double motor_position(std::size_t j, double q_joint) const;
  [[nodiscard]] double motor_torque(std::size_t j, double q_motor, double qd_motor) const;
  [[nodiscard]] bool lose();

  ActuatorsConfig config_;
  std::size_t count_ = 0;
  std::int64_t latency_ns_ = 0;
  std::uint64_t loss_threshold_ = 0;  ///< lost when a 64-bit draw is below this
  std::array<ActuatorState, kMaxJoints> state_{};
  std::deque<Pending> pending_;  ///< ordered by due time (constant latency keeps arrival order)
  std::uint64_t rng_ = 0;
  EmulatorCounters counters_;
};

/// Serves an emulator over a bus end: drains every pending frame (stamped now_ns, answered from
/// the joint state), then sends the replies due. Returns false once the peer has closed the bus.
bool service_bus(bus::CanBus& bus, ActuatorEmulator& emulator, std::int64_t now_ns,
                 std::span<const double> q_rad, std::span<const double> qd_rad_s);

}  // namespace imp::sim
