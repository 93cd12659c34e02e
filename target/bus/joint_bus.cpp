#include "target/bus/joint_bus.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "shared/config/config.hpp"

namespace imp::bus {
namespace {

namespace mit = proto::mit;

constexpr std::int64_t kMaxMotorId = 255;  // a reply names its motor in one byte
constexpr std::int64_t kMaxPollFrames = 1024;

std::string joint_prefix(std::size_t j) {
  return "actuator[" + std::to_string(j) + "]: ";
}

// Problems of one actuator on its own (no cross-actuator checks).
std::string actuator_problem(const ActuatorConfig& a) {
  if (a.id < 1 || a.id > kMaxMotorId) {
    return "id " + std::to_string(a.id) + " is outside 1..255";
  }
  if (a.reply_can_id < 0 || a.reply_can_id > static_cast<std::int64_t>(proto::kCanSffMask)) {
    return "reply_can_id " + std::to_string(a.reply_can_id) + " is not an 11-bit id (0..2047)";
  }
  if (a.direction != 1 && a.direction != -1) {
    return "direction " + std::to_string(a.direction) + " must be +1 or -1";
  }
  if (!std::isfinite(a.position_offset_rad)) return "position_offset is not finite";
  if (const char* p = mit::scaling_problem(a.scaling)) return std::string("scaling: ") + p;
  if (!(a.torque_limit_nm > 0.0) || !std::isfinite(a.torque_limit_nm)) {
    return "torque_limit must be positive and finite";
  }
  if (a.torque_limit_nm > a.scaling.t_max_nm || -a.torque_limit_nm < a.scaling.t_min_nm) {
    return "torque_limit " + std::to_string(a.torque_limit_nm) +
           " Nm exceeds the scaling's torque range [" + std::to_string(a.scaling.t_min_nm) + ", " +
           std::to_string(a.scaling.t_max_nm) + "] Nm";
  }
  return {};
}

// Problems between actuators.
std::string cross_problem(const JointBusConfig& c) {
  for (std::size_t i = 0; i < c.joint_count; ++i) {
    for (std::size_t j = 0; j < c.joint_count; ++j) {
      if (i == j) continue;
      if (j > i && c.actuators[i].id == c.actuators[j].id) {
        return joint_prefix(j) + "id " + std::to_string(c.actuators[j].id) +
               " is also the id of actuator[" + std::to_string(i) + "]";
      }
      if (c.actuators[i].reply_can_id == c.actuators[j].id) {
        return joint_prefix(i) + "reply_can_id " + std::to_string(c.actuators[i].reply_can_id) +
               " is the command id of actuator[" + std::to_string(j) +
               "]; its commands would be read as replies";
      }
    }
  }
  return {};
}

std::uint8_t bit(std::size_t joint) {
  return static_cast<std::uint8_t>(1U << joint);
}

}  // namespace

// ---- configuration ---------------------------------------------------------------------------

void bind(config::Section& s, mit::ActuatorScaling& sc) {
  s.number("p_min", sc.p_min_rad, {}, "rad", "position of count 0 (firmware P_MIN)");
  s.number("p_max", sc.p_max_rad, {}, "rad", "position of count 65535 (firmware P_MAX)");
  s.number("v_min", sc.v_min_rad_s, {}, "rad/s", "velocity of count 0 (firmware V_MIN)");
  s.number("v_max", sc.v_max_rad_s, {}, "rad/s", "velocity of count 4095 (firmware V_MAX)");
  s.number("kp_min", sc.kp_min_nm_rad, {0.0, 0.0}, "Nm/rad",
           "position gain of count 0 (must be 0)");
  s.number("kp_max", sc.kp_max_nm_rad, {0.0, 1e6}, "Nm/rad",
           "position gain of count 4095 (firmware KP_MAX)");
  s.number("kd_min", sc.kd_min_nm_s_rad, {0.0, 0.0}, "Nm.s/rad",
           "damping gain of count 0 (must be 0)");
  s.number("kd_max", sc.kd_max_nm_s_rad, {0.0, 1e4}, "Nm.s/rad",
           "damping gain of count 4095 (firmware KD_MAX)");
  s.number("t_min", sc.t_min_nm, {}, "Nm", "torque of count 0 (firmware T_MIN)");
  s.number("t_max", sc.t_max_nm, {}, "Nm", "torque of count 4095 (firmware T_MAX)");
  if (s.reading()) {
    if (const char* p = mit::scaling_problem(sc)) s.fail("p_min", p);
  }
}

void bind(config::Section& s, ActuatorConfig& a) {
  s.integer("id", a.id, {1, kMaxMotorId}, "motor id: CAN id of commands, data[0] of replies");
  s.integer("reply_can_id", a.reply_can_id, {0, static_cast<std::int64_t>(proto::kCanSffMask)},
            "CAN id the replies arrive with (mini-cheetah firmware: 0, the master id)");
  s.integer("direction", a.direction, {-1, 1}, "+1 or -1: joint rotation sign per motor rotation");
  s.number("position_offset", a.position_offset_rad, {-100.0, 100.0}, "rad",
           "joint position at motor position 0");
  s.number("torque_limit", a.torque_limit_nm, {0.0, 1e4}, "Nm",
           "the commanded torque magnitude is clamped to this (joint side)");
  s.table(
      "scaling", [&](config::Section& t) { bind(t, a.scaling); },
      "field ranges of the actuator firmware (motor side)");
  if (s.reading()) {
    if (a.direction == 0) s.fail("direction", "must be +1 or -1");
    if (!(a.torque_limit_nm > 0.0)) s.fail("torque_limit", "must be positive");
    if (a.torque_limit_nm > a.scaling.t_max_nm || -a.torque_limit_nm < a.scaling.t_min_nm) {
      s.fail("torque_limit", "exceeds the scaling's torque range [t_min, t_max]");
    }
  }
}

void bind(config::Section& s, JointBusConfig& c) {
  s.integer("max_frames_per_poll", c.max_frames_per_poll, {1, kMaxPollFrames},
            "most frames one poll() reads per tick");
  s.table_array(
      "actuator", c.joint_count, proto::kMaxJoints,
      [&](std::size_t i, config::Section& a) { bind(a, c.actuators[i]); },
      "one entry per joint, in joint order (its length is the joint count)");
  if (s.reading()) {
    if (c.joint_count == 0) {
      s.fail("actuator", "at least one [[actuator]] is needed");
    } else if (const std::string p = cross_problem(c); !p.empty()) {
      s.fail("actuator", p);
    }
  }
}

std::string validate(const JointBusConfig& c) {
  if (c.joint_count < 1 || c.joint_count > proto::kMaxJoints) {
    return "joint count " + std::to_string(c.joint_count) + " is outside 1.." +
           std::to_string(proto::kMaxJoints);
  }
  if (c.max_frames_per_poll < 1 || c.max_frames_per_poll > kMaxPollFrames) {
    return "max_frames_per_poll " + std::to_string(c.max_frames_per_poll) + " is outside 1.." +
           std::to_string(kMaxPollFrames);
  }
  for (std::size_t j = 0; j < c.joint_count; ++j) {
    if (const std::string p = actuator_problem(c.actuators[j]); !p.empty()) {
      return joint_prefix(j) + p;
    }
  }
  return cross_problem(c);
}

std::vector<std::uint32_t> reply_can_ids(const JointBusConfig& c) {
  std::vector<std::uint32_t> ids;
  for (std::size_t j = 0; j < c.joint_count && j < proto::kMaxJoints; ++j) {
    const auto id = static_cast<std::uint32_t>(c.actuators[j].reply_can_id);
    if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
  }
  return ids;
}

// ---- the per-tick layer ----------------------------------------------------------------------

JointBus::JointBus(CanBus& bus, const JointBusConfig& config) : bus_(bus) {
  if (const std::string p = validate(config); !p.empty()) {
    throw std::invalid_argument("joint bus configuration: " + p);
  }
  joint_count_ = config.joint_count;
  max_frames_per_poll_ = static_cast<std::uint16_t>(config.max_frames_per_poll);
  actuators_ = config.actuators;
}

SendResult JointBus::send_all(const std::array<proto::CanFrame, proto::kMaxJoints>& frames,
                              SendResult result) {
  for (std::size_t j = 0; j < joint_count_; ++j) {
    const BusStatus st = bus_.send(frames[j]);
    if (st == BusStatus::kOk) {
      ++result.queued;
    } else {
      ++result.dropped;
      result.bus = st;
    }
  }
  counters_.commands_sent += result.queued;
  counters_.commands_dropped += result.dropped;
  for (std::size_t j = 0; j < joint_count_; ++j) {
    if ((result.saturated_mask & bit(j)) != 0) ++counters_.commands_saturated;
    if ((result.non_finite_mask & bit(j)) != 0) ++counters_.commands_non_finite;
  }
  return result;
}

SendResult JointBus::send_torques(std::span<const double> tau_nm) {
  SendResult result;
  if (tau_nm.size() != joint_count_) {
    result.wrong_size = true;
    return result;
  }
  std::array<proto::CanFrame, proto::kMaxJoints> frames{};
  for (std::size_t j = 0; j < joint_count_; ++j) {
    const ActuatorConfig& a = actuators_[j];
    const double limit = a.torque_limit_nm;
    const double tau = tau_nm[j];
    mit::Command command;  // kp = kd = 0, p = v = 0
    bool clamped = false;
    if (std::isfinite(tau)) {
      const double tau_joint = std::clamp(tau, -limit, limit);
      clamped = tau_joint != tau;
      command.t_nm = static_cast<double>(a.direction) * tau_joint;
    } else {
      command.t_nm = tau;  // the codec turns it into the safe frame and says so
    }
    const mit::EncodeResult enc =
        mit::encode_command_frame(static_cast<std::uint32_t>(a.id), command, a.scaling, frames[j]);
    if (enc.status == mit::EncodeStatus::kNonFinite) {
      result.non_finite_mask = static_cast<std::uint8_t>(result.non_finite_mask | bit(j));
    } else if (clamped || enc.status == mit::EncodeStatus::kSaturated) {
      result.saturated_mask = static_cast<std::uint8_t>(result.saturated_mask | bit(j));
    }
  }
  return send_all(frames, result);
}

SendResult JointBus::send_damping(double kd_nm_s_rad) {
  SendResult result;
  std::array<proto::CanFrame, proto::kMaxJoints> frames{};
  for (std::size_t j = 0; j < joint_count_; ++j) {
    const ActuatorConfig& a = actuators_[j];
    mit::Command command;  // kp = 0, p = v = 0, t = 0
    command.kd_nm_s_rad = kd_nm_s_rad;
    const mit::EncodeResult enc =
        mit::encode_command_frame(static_cast<std::uint32_t>(a.id), command, a.scaling, frames[j]);
    if (enc.status == mit::EncodeStatus::kNonFinite) {
      result.non_finite_mask = static_cast<std::uint8_t>(result.non_finite_mask | bit(j));
    } else if (enc.status == mit::EncodeStatus::kSaturated) {
      result.saturated_mask = static_cast<std::uint8_t>(result.saturated_mask | bit(j));
    }
  }
  return send_all(frames, result);
}

SendResult JointBus::send_special(mit::SpecialCommand command) {
  std::array<proto::CanFrame, proto::kMaxJoints> frames{};
  for (std::size_t j = 0; j < joint_count_; ++j) {
    frames[j] = mit::make_special_frame(static_cast<std::uint32_t>(actuators_[j].id), command);
  }
  return send_all(frames, SendResult{});
}

SendResult JointBus::enter_motor_mode() {
  return send_special(mit::SpecialCommand::kEnterMotorMode);
}
SendResult JointBus::exit_motor_mode() {
  return send_special(mit::SpecialCommand::kExitMotorMode);
}
SendResult JointBus::set_zero() {
  return send_special(mit::SpecialCommand::kSetZero);
}

std::size_t JointBus::joint_of(std::uint32_t can_id, std::uint8_t motor_id) const {
  for (std::size_t j = 0; j < joint_count_; ++j) {
    const ActuatorConfig& a = actuators_[j];
    if (static_cast<std::uint32_t>(a.reply_can_id) == can_id &&
        static_cast<std::int64_t>(motor_id) == a.id) {
      return j;
    }
  }
  return joint_count_;
}

PollResult JointBus::poll(std::int64_t now_ns) {
  PollResult result;
  while (true) {
    if (result.frames >= max_frames_per_poll_) {
      result.limit_reached = true;
      result.bus = BusStatus::kOk;
      break;
    }
    proto::CanFrame frame;
    const BusStatus st = bus_.receive(frame);
    if (st == BusStatus::kErrorFrame) {
      ++result.frames;
      ++result.error_frames;
      continue;
    }
    if (st != BusStatus::kOk) {
      result.bus = st;
      break;
    }
    ++result.frames;
    mit::ReplyCounts counts;
    const mit::DecodeStatus ds = mit::parse_reply(frame, counts);
    if (ds != mit::DecodeStatus::kOk) {
      // With a standard id that some actuator replies on, it was meant for us and is broken.
      bool reply_id = false;
      for (std::size_t j = 0; j < joint_count_; ++j) {
        reply_id =
            reply_id || (frame.is_standard_data() &&
                         static_cast<std::uint32_t>(actuators_[j].reply_can_id) == frame.id());
      }
      if (reply_id) {
        ++result.malformed;
        ++counters_.replies_malformed;
      } else {
        ++result.unknown;
        ++counters_.replies_unknown;
      }
      continue;
    }
    const std::size_t j = joint_of(frame.id(), counts.motor_id);
    if (j == joint_count_) {
      ++result.unknown;
      ++counters_.replies_unknown;
      continue;
    }
    const ActuatorConfig& a = actuators_[j];
    const mit::Reply r = mit::reply_from_counts(counts, a.scaling);
    const double sign = static_cast<double>(a.direction);
    JointFeedback& f = feedback_[j];
    f.q_rad = sign * r.p_rad + a.position_offset_rad;
    f.qd_rad_s = sign * r.v_rad_s;
    f.tau_nm = sign * r.t_nm;
    f.last_reply_ns = now_ns;
    ++f.reply_count;
    ++result.replies;
    ++counters_.replies;
  }
  return result;
}

std::int64_t JointBus::feedback_age_ns(std::size_t joint, std::int64_t now_ns) const {
  const JointFeedback& f = feedback_[joint];
  if (f.reply_count == 0) return kNeverNs;
  return now_ns > f.last_reply_ns ? now_ns - f.last_reply_ns : 0;
}

std::int64_t JointBus::max_feedback_age_ns(std::int64_t now_ns) const {
  std::int64_t oldest = 0;
  for (std::size_t j = 0; j < joint_count_; ++j) {
    oldest = std::max(oldest, feedback_age_ns(j, now_ns));
  }
  return oldest;
}

}  // namespace imp::bus
