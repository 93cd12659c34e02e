// In-process actuators for `--can loopback`: a thread on the far end of a socketpair that
// answers every MIT command frame the way the mini-cheetah firmware does (reply with position,
// velocity and the torque of its impedance law) while holding fixed joint positions. It lets
// imp-target run end to end without hardware or a simulator; it has no dynamics.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "target/bus/can_bus.hpp"
#include "target/bus/joint_bus.hpp"

namespace imp::app {

class LoopbackActuators {
 public:
  /// `bus` (the far end) must outlive this object. q_joint: joint-side positions [rad].
  LoopbackActuators(bus::CanBus& bus, const bus::JointBusConfig& config,
                    const std::array<double, proto::kMaxJoints>& q_joint);
  ~LoopbackActuators();
  void start();
  void stop();

  [[nodiscard]] std::uint64_t commands() const { return commands_.load(); }
  [[nodiscard]] std::uint64_t damping_frames() const { return damping_.load(); }
  [[nodiscard]] std::uint64_t enter_frames() const { return enter_.load(); }
  [[nodiscard]] std::uint64_t exit_frames() const { return exit_.load(); }

 private:
  void run();

  bus::CanBus& bus_;
  bus::JointBusConfig config_;
  std::array<double, proto::kMaxJoints> q_motor_{};
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> commands_{0}, damping_{0}, enter_{0}, exit_{0};
};

}  // namespace imp::app
