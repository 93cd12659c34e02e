#include "target/app/loopback_actuators.hpp"

#include <chrono>
#include <cmath>

#include "protocol/can/mit_frame.hpp"

namespace imp::app {

LoopbackActuators::LoopbackActuators(bus::CanBus& bus, const bus::JointBusConfig& config,
                                     const std::array<double, proto::kMaxJoints>& q_joint)
    : bus_(bus), config_(config) {
  for (std::size_t j = 0; j < config.joint_count; ++j) {
    const bus::ActuatorConfig& a = config.actuators[j];
    q_motor_[j] = static_cast<double>(a.direction) * (q_joint[j] - a.position_offset_rad);
  }
}

LoopbackActuators::~LoopbackActuators() {
  stop();
}

void LoopbackActuators::start() {
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void LoopbackActuators::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void LoopbackActuators::run() {
  namespace mit = proto::mit;
  proto::CanFrame frame;
  while (!stop_.load(std::memory_order_relaxed)) {
    const bus::BusStatus st = bus_.receive(frame);
    if (st == bus::BusStatus::kClosed) break;
    if (st != bus::BusStatus::kOk) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    std::size_t j = 0;
    while (j < config_.joint_count &&
           static_cast<std::uint32_t>(config_.actuators[j].id) != frame.id())
      ++j;
    if (j == config_.joint_count) continue;
    const bus::ActuatorConfig& a = config_.actuators[j];
    double tau = 0.0;
    if (const auto special = mit::special_command_of(frame)) {
      if (*special == mit::SpecialCommand::kEnterMotorMode) ++enter_;
      if (*special == mit::SpecialCommand::kExitMotorMode) ++exit_;
    } else if (frame.len == mit::kCommandLength) {
      const mit::Command c = mit::command_from_counts(
          mit::unpack_command(std::span<const std::uint8_t, 8>(frame.data.data(), 8)), a.scaling);
      ++commands_;
      if (c.kp_nm_rad == 0.0 && c.kd_nm_s_rad > 0.0 && std::abs(c.t_nm) < 0.01) ++damping_;
      tau = c.kp_nm_rad * (c.p_rad - q_motor_[j]) + c.kd_nm_s_rad * c.v_rad_s + c.t_nm;
    } else {
      continue;
    }
    proto::CanFrame reply;
    (void)mit::encode_reply_frame(static_cast<std::uint32_t>(a.reply_can_id),
                                  {static_cast<std::uint8_t>(a.id), q_motor_[j], 0.0, tau},
                                  a.scaling, reply);
    (void)bus_.send(reply);
  }
}

}  // namespace imp::app
