// The per-tick actuator layer: N ≤ proto::kMaxJoints joints, one MIT-frame actuator each, over
// any CanBus.
//
// Joint side vs motor side. The controller speaks joint quantities (q, q̇, τ of the URDF's
// joints); the actuator speaks motor quantities. Per actuator:
//   q_joint  = direction · q_motor + position_offset
//   q̇_joint  = direction · q̇_motor
//   τ_joint  = direction · τ_motor
//
// The controller's tick (5 ms) uses it like this:
//   const PollResult in = joints.poll(now_ns);                 // drain replies, never waits
//   if (joints.max_feedback_age_ns(now_ns) > limit_ns) → FAULT
//   ... compute τ from joints.feedback(j) ...
//   const SendResult out = joints.send_torques(tau_nm);        // or send_damping(kd) in FAULT
//
// Construction is configuration time (validates, may throw std::invalid_argument). Every other
// member function is allocation-free, lock-free, exception-free and non-blocking.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "protocol/can/mit_frame.hpp"
#include "protocol/capacities.hpp"
#include "target/bus/can_bus.hpp"

namespace imp::config {
class Section;
}

namespace imp::bus {

static_assert(proto::kMaxJoints <= 8, "joint masks are 8-bit");

/// One actuator: ids, mounting, scaling, limit. Defaults: a mini-cheetah-firmware actuator.
struct ActuatorConfig {
  /// Motor id: the CAN id of its commands and the first byte of its replies, 1..255.
  std::int64_t id = 1;
  /// The CAN id its replies arrive with. The mini-cheetah firmware answers on the master id 0
  /// and names itself in data[0]; other firmwares answer on their own id.
  std::int64_t reply_can_id = 0;
  /// +1 or −1: the sign between motor and joint rotation.
  std::int64_t direction = 1;
  /// Joint position at motor position 0 [rad].
  double position_offset_rad = 0.0;
  /// The actuator firmware's field ranges (motor side).
  proto::mit::ActuatorScaling scaling;
  /// |τ| sent is clamped to this [Nm]; must lie inside the scaling's torque range.
  double torque_limit_nm = 6.0;
};

struct JointBusConfig {
  std::size_t joint_count = 5;
  std::array<ActuatorConfig, proto::kMaxJoints> actuators = default_actuators();
  /// Most frames one poll() reads, so a babbling bus cannot eat the tick.
  std::int64_t max_frames_per_poll = 64;

  /// Actuators with ids 1..kMaxJoints, all else default.
  static constexpr std::array<ActuatorConfig, proto::kMaxJoints> default_actuators() {
    std::array<ActuatorConfig, proto::kMaxJoints> a{};
    for (std::size_t i = 0; i < a.size(); ++i)
      a[i].id = static_cast<std::int64_t>(i + 1);
    return a;
  }
};

/// The scaling keys: p_min, p_max, v_min, …, t_max.
void bind(config::Section& s, proto::mit::ActuatorScaling& scaling);
/// One [[actuator]] entry: id, reply_can_id, direction, position_offset, torque_limit,
/// [scaling].
void bind(config::Section& s, ActuatorConfig& actuator);
/// max_frames_per_poll and the [[actuator]] array (its length is the joint count).
void bind(config::Section& s, JointBusConfig& config);

/// Why a configuration is unusable, naming the joint and field; empty when it is fine.
/// Checks: joint count 1..kMaxJoints, ids 1..255 and distinct, reply ids ≤ 0x7FF and not
/// another joint's command id, direction ±1, finite offset, scaling_problem(), torque limit
/// > 0 and inside the torque range.
[[nodiscard]] std::string validate(const JointBusConfig& config);

/// The distinct reply CAN ids of a configuration: the SocketCAN receive filter.
[[nodiscard]] std::vector<std::uint32_t> reply_can_ids(const JointBusConfig& config);

/// What one joint's actuator last reported (joint side).
struct JointFeedback {
  double q_rad = 0.0;
  double qd_rad_s = 0.0;
  double tau_nm = 0.0;
  std::int64_t last_reply_ns = 0;  ///< the poll() time it arrived at; valid if reply_count > 0
  std::uint64_t reply_count = 0;
};

/// The outcome of one send_*() call.
struct [[nodiscard]] SendResult {
  std::uint8_t queued = 0;           ///< frames the bus accepted
  std::uint8_t dropped = 0;          ///< frames the bus refused (full queue, error, closed)
  std::uint8_t saturated_mask = 0;   ///< bit j: joint j's command was clamped (limit or range)
  std::uint8_t non_finite_mask = 0;  ///< bit j: NaN/Inf input → zero-torque, zero-gain frame
  bool wrong_size = false;           ///< the torque span did not have joint_count entries
  BusStatus bus = BusStatus::kOk;    ///< the last non-kOk bus status, else kOk
  /// Every frame queued, from finite inputs (saturation is allowed: it is a limit doing its job).
  [[nodiscard]] bool ok() const { return dropped == 0 && non_finite_mask == 0 && !wrong_size; }
};

/// The outcome of one poll().
struct [[nodiscard]] PollResult {
  std::uint16_t frames = 0;     ///< frames read (data and error frames)
  std::uint16_t replies = 0;    ///< replies that updated a joint
  std::uint16_t unknown = 0;    ///< data frames from no configured actuator
  std::uint16_t malformed = 0;  ///< frames with a configured reply id that did not decode
  std::uint16_t error_frames = 0;
  bool limit_reached = false;         ///< stopped at max_frames_per_poll; more may be pending
  BusStatus bus = BusStatus::kEmpty;  ///< the status that ended the drain (kEmpty normally)
  [[nodiscard]] bool ok() const {
    return bus == BusStatus::kEmpty && malformed == 0 && !limit_reached;
  }
};

/// Counters of the joint layer (the bus has its own: bus().counters()).
struct JointBusCounters {
  std::uint64_t commands_sent = 0;
  std::uint64_t commands_dropped = 0;
  std::uint64_t commands_saturated = 0;
  std::uint64_t commands_non_finite = 0;
  std::uint64_t replies = 0;
  std::uint64_t replies_unknown = 0;
  std::uint64_t replies_malformed = 0;
};

class JointBus {
 public:
  /// Feedback age of a joint that never replied.
  static constexpr std::int64_t kNeverNs = std::numeric_limits<std::int64_t>::max();

  /// Configuration time. @throws std::invalid_argument with validate()'s text.
  /// `bus` must outlive this object.
  JointBus(CanBus& bus, const JointBusConfig& config);

  /// One pure-torque frame per joint: kp = kd = 0, p = v = 0, t = τ (joint side, [Nm]) clamped
  /// to ±torque_limit_nm and to the actuator's range. A NaN/Inf τ sends that joint the
  /// zero-torque, zero-gain frame. A span of the wrong size sends nothing.
  /// @note real-time safe
  SendResult send_torques(std::span<const double> tau_nm);

  /// One damping frame per joint: kp = 0, p = v = 0, t = 0, the given kd [Nm·s/rad] (clamped to
  /// the actuator's kd range): the actuator damps locally — the defined safe behaviour in FAULT.
  /// A NaN/Inf kd sends every joint the zero-torque, zero-gain frame (non_finite_mask); a
  /// negative kd is clamped to 0 (saturated_mask), which is the same frame.
  /// @note real-time safe
  SendResult send_damping(double kd_nm_s_rad);

  /// Special frames to every joint. @note real-time safe
  SendResult enter_motor_mode();
  SendResult exit_motor_mode();
  /// Makes each actuator's present position its zero. Not for a running loop.
  SendResult set_zero();

  /// Drains pending frames (at most max_frames_per_poll), updating each joint's feedback with
  /// its replies; `now_ns` (monotonic clock) is stamped as their arrival time.
  /// @note real-time safe
  PollResult poll(std::int64_t now_ns);

  [[nodiscard]] std::size_t joint_count() const { return joint_count_; }
  /// @pre joint < joint_count()
  [[nodiscard]] const JointFeedback& feedback(std::size_t joint) const { return feedback_[joint]; }
  /// now − time of the joint's last reply [ns]; kNeverNs if it never replied; 0 if now is
  /// earlier than the reply. @pre joint < joint_count()
  [[nodiscard]] std::int64_t feedback_age_ns(std::size_t joint, std::int64_t now_ns) const;
  /// The oldest feedback over all joints [ns] (the controller's FAULT check).
  [[nodiscard]] std::int64_t max_feedback_age_ns(std::int64_t now_ns) const;

  [[nodiscard]] const JointBusCounters& counters() const { return counters_; }
  [[nodiscard]] const CanBus& bus() const { return bus_; }
  [[nodiscard]] const ActuatorConfig& actuator(std::size_t joint) const {
    return actuators_[joint];
  }

 private:
  SendResult send_all(const std::array<proto::CanFrame, proto::kMaxJoints>& frames,
                      SendResult result);
  SendResult send_special(proto::mit::SpecialCommand command);
  /// Index of the joint whose replies carry (can_id, motor_id), or joint_count_.
  [[nodiscard]] std::size_t joint_of(std::uint32_t can_id, std::uint8_t motor_id) const;

  CanBus& bus_;
  std::size_t joint_count_ = 0;
  std::uint16_t max_frames_per_poll_ = 0;
  std::array<ActuatorConfig, proto::kMaxJoints> actuators_{};
  std::array<JointFeedback, proto::kMaxJoints> feedback_{};
  JointBusCounters counters_;
};

}  // namespace imp::bus
