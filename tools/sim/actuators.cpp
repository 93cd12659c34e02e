#include "tools/sim/actuators.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "tools/sim/internal.hpp"

namespace imp::sim {
ActuatorEmulator::ActuatorEmulator(const ActuatorsConfig& config, std::uint64_t seed)
    : config_(config), count_(config.count), rng_(seed ^ 0xA5A5A5A55A5A5A5Aull) {
  if (const std::string p = bus::validate(config.joint_bus_config()); !p.empty()) {
    throw std::invalid_argument("actuator emulation: " + p);
  }
  latency_ns_ = std::llround(config.reply_latency_s * 1e9);
  const double p = std::clamp(config.frame_loss_probability, 0.0, 1.0);
  loss_threshold_ = p >= 1.0 ? std::numeric_limits<std::uint64_t>::max()
                             : static_cast<std::uint64_t>(std::ldexp(p, 64));
}

bool ActuatorEmulator::lose() {
  if (loss_threshold_ == 0) return false;
  return detail::splitmix64(rng_) < loss_threshold_;
}

double ActuatorEmulator::motor_position(std::size_t j, double q_joint) const {
  const bus::ActuatorConfig& a = config_.actuator[j].bus;
  const double raw = static_cast<double>(a.direction) * (q_joint - a.position_offset_rad);
  return raw - state_[j].zero_motor_rad;
}

double ActuatorEmulator::motor_torque(std::size_t j, double q_motor, double qd_motor) const {
  const ActuatorState& s = state_[j];
  if (!s.motor_mode || !s.has_command) return 0.0;
  const proto::mit::Command& c = s.command;
  const double tau =
      c.kp_nm_rad * (c.p_rad - q_motor) + c.kd_nm_s_rad * (c.v_rad_s - qd_motor) + c.t_nm;
  const double limit = config_.actuator[j].bus.torque_limit_nm;
  return std::clamp(tau, -limit, limit);
}

void ActuatorEmulator::on_frame(const proto::CanFrame& frame, std::int64_t now_ns,
                                std::span<const double> q_rad, std::span<const double> qd_rad_s) {
  if (!frame.is_standard_data()) {
    ++counters_.frames_malformed;
    return;
  }
  std::size_t j = 0;
  while (j < count_ && static_cast<std::uint32_t>(config_.actuator[j].bus.id) != frame.id()) ++j;
  if (j == count_) {
    ++counters_.frames_unknown;
    return;
  }
  ActuatorState& s = state_[j];
  ++s.frames;
  if (lose()) {
    ++s.frames_lost;
    return;
  }
  if (frame.len != proto::mit::kCommandLength) {
    ++counters_.frames_malformed;
    return;
  }
  const bus::ActuatorConfig& a = config_.actuator[j].bus;
  if (const auto special = proto::mit::special_command_of(frame)) {
    ++s.specials;
    switch (*special) {
      case proto::mit::SpecialCommand::kEnterMotorMode:
        s.motor_mode = true;
        break;
      case proto::mit::SpecialCommand::kExitMotorMode:
        s.motor_mode = false;
        break;
      case proto::mit::SpecialCommand::kSetZero:
        s.zero_motor_rad += motor_position(j, q_rad[j]);
        break;
    }
  } else {
    proto::mit::Command c;
    if (proto::mit::decode_command_frame(frame, a.scaling, c) != proto::mit::DecodeStatus::kOk) {
      ++counters_.frames_malformed;
      return;
    }
    if (s.motor_mode) {  // the firmware ignores commands at rest (but still answers)
      s.command = c;
      s.has_command = true;
      ++s.commands;
    }
  }

  // The answer: the state when the frame arrived, sent after the latency.
  const double dir = static_cast<double>(a.direction);
  proto::mit::Reply r;
  r.motor_id = static_cast<std::uint8_t>(a.id);
  r.p_rad = motor_position(j, q_rad[j]);
  r.v_rad_s = dir * qd_rad_s[j];
  r.t_nm = motor_torque(j, r.p_rad, r.v_rad_s);
  proto::CanFrame reply;
  (void)proto::mit::encode_reply_frame(static_cast<std::uint32_t>(a.reply_can_id), r, a.scaling,
                                       reply);
  const double silent_from = config_.actuator[j].silent_from_s;
  const bool scheduled_silent =
      silent_from >= 0.0 && now_ns >= std::llround(silent_from * 1e9);
  if (s.silent || scheduled_silent) {
    ++s.replies_suppressed;
    return;
  }
  if (lose()) {
    ++s.replies_lost;
    return;
  }
  pending_.push_back({now_ns + latency_ns_, reply});
  ++s.replies_sent;
}

void ActuatorEmulator::joint_torques(std::span<const double> q_rad,
                                     std::span<const double> qd_rad_s,
                                     std::span<double> tau_nm) const {
  for (std::size_t j = 0; j < count_ && j < tau_nm.size(); ++j) {
    const double dir = static_cast<double>(config_.actuator[j].bus.direction);
    tau_nm[j] = dir * motor_torque(j, motor_position(j, q_rad[j]), dir * qd_rad_s[j]);
  }
}

std::size_t ActuatorEmulator::take_due_replies(std::int64_t now_ns,
                                               std::deque<proto::CanFrame>& out) {
  std::size_t n = 0;
  while (!pending_.empty() && pending_.front().due_ns <= now_ns) {
    out.push_back(pending_.front().frame);
    pending_.pop_front();
    ++n;
  }
  return n;
}

std::int64_t ActuatorEmulator::next_reply_due_ns() const {
  return pending_.empty() ? std::numeric_limits<std::int64_t>::max() : pending_.front().due_ns;
}

void ActuatorEmulator::set_silent(std::size_t joint, bool silent) {
  if (joint >= count_) throw std::out_of_range("set_silent: no joint " + std::to_string(joint));
  state_[joint].silent = silent;
}

bool service_bus(bus::CanBus& bus, ActuatorEmulator& emulator, std::int64_t now_ns,
                 std::span<const double> q_rad, std::span<const double> qd_rad_s) {
  proto::CanFrame frame;
  for (;;) {
    const bus::BusStatus st = bus.receive(frame);
    if (st == bus::BusStatus::kOk) {
      emulator.on_frame(frame, now_ns, q_rad, qd_rad_s);
    } else if (st == bus::BusStatus::kClosed) {
      return false;
    } else if (st != bus::BusStatus::kErrorFrame) {
      break;  // kEmpty (or an error: try again next time)
    }
  }
  thread_local std::deque<proto::CanFrame> due;
  due.clear();
  emulator.take_due_replies(now_ns, due);
  for (const proto::CanFrame& f : due) {
    if (bus.send(f) == bus::BusStatus::kClosed) return false;
  }
  return true;
}

}  // namespace imp::sim
