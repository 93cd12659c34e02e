// The simulated world: the arm of the repository's URDF in MuJoCo 2.2.2, stepped with joint
// torques, plus the breathing balloon and its contact force on the tool tip.
//
// MuJoCo's URDF import keeps joint ranges, damping and friction (frictionloss) but has no notion
// of effort limits (the URDF has no actuators), so the torque saturation is applied here; the
// scenario can switch damping and friction off. MuJoCo's own contacts are disabled (self-collision
// is not simulated): the only contact is the balloon's, computed by Balloon::contact() from the
// state at the start of each step and applied as an external force (xfrc_applied on the
// `tool_tip` body). The tool tip is a ball of radius object.contact.tip_radius_m whose front
// point is the `tool_tip` origin (its centre lies tip_radius_m behind it along the tool z axis),
// so contact starts when the tool_tip origin reaches the surface along the tool axis.
//
// Clock: virtual, now_ns() = steps × timestep_ns; nothing here reads the wall clock.
// MuJoCo headers stay in world.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"
#include "tools/sim/balloon.hpp"
#include "tools/sim/renderer.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::sim {

/// What one physics step saw and applied: the state at its start, the torques and the contact
/// force held constant over it. One such record per step is the physics ground truth.
struct StepRecord {
  std::int64_t t_ns = 0;  ///< start of the step
  double radius_m = 0.0;  ///< R(t)
  std::size_t joint_count = 0;
  std::array<double, kMaxJoints> q_rad{};
  std::array<double, kMaxJoints> qd_rad_s{};
  std::array<double, kMaxJoints> tau_nm{};  ///< applied (after saturation)
  Eigen::Isometry3d T_base_tool = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_tool_base_m_s = Eigen::Vector3d::Zero();
  ContactState contact;
};

class World {
 public:
  /// Loads the URDF, configures MuJoCo and sets the initial joints. Throws std::runtime_error
  /// naming the file on a load failure, a missing `tool_tip` body, an unsupported collision
  /// geometry, or a joint count that disagrees with the scenario.
  explicit World(const Scenario& scenario);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// One physics step of timestep_ns with the current joint torques and the balloon's contact.
  /// Throws std::runtime_error if MuJoCo reports an unstable simulation.
  void step();

  [[nodiscard]] std::int64_t now_ns() const;
  [[nodiscard]] double now_s() const { return 1e-9 * static_cast<double>(now_ns()); }
  [[nodiscard]] std::int64_t timestep_ns() const;

  [[nodiscard]] std::size_t joint_count() const;
  [[nodiscard]] const std::vector<std::string>& joint_names() const;
  /// Sets the torques held over the next steps [N·m], saturated at ±torque_limits_nm().
  /// Throws std::invalid_argument for a wrong count or a non-finite value.
  void set_joint_torques(std::span<const double> tau_nm);
  [[nodiscard]] std::span<const double> joint_torques() const;  ///< as applied (saturated)
  /// A force on the tool tip from outside the robot (a person guiding the arm in TEACH mode)
  /// [N, base frame], applied at the `tool_tip` origin and held over the next steps on top of
  /// the balloon's contact. Zero (the default) switches it off. Throws std::invalid_argument
  /// on a non-finite force.
  void set_tool_external_force(const Eigen::Vector3d& force_base_n);
  [[nodiscard]] const Eigen::Vector3d& tool_external_force() const { return external_force_n_; }
  [[nodiscard]] std::span<const double> torque_limits_nm() const;
  [[nodiscard]] std::span<const double> joint_positions() const;   ///< q [rad] at now
  [[nodiscard]] std::span<const double> joint_velocities() const;  ///< q̇ [rad/s] at now
  /// Overwrites the joint state (tests, initialisation) and updates the kinematics.
  void set_joint_state(std::span<const double> q_rad, std::span<const double> qd_rad_s);

  /// Pose of the `tool_tip` frame in the base frame at now.
  [[nodiscard]] Eigen::Isometry3d tool_pose() const;
  /// Linear velocity of the tool tip in the base frame at now [m/s].
  [[nodiscard]] Eigen::Vector3d tool_velocity() const;

  [[nodiscard]] double object_radius_m(double t_s) const { return balloon_.radius_m(t_s); }
  [[nodiscard]] double object_radius_m() const { return balloon_.radius_m(now_s()); }
  /// The contact applied during the last step (computed from the state at its start).
  [[nodiscard]] const ContactState& contact() const { return last_.contact; }
  /// The contact the current state would produce (what a force sensor reads at now).
  [[nodiscard]] ContactState contact_now() const;
  [[nodiscard]] const StepRecord& last_step() const { return last_; }
  [[nodiscard]] const Balloon& balloon() const { return balloon_; }

  /// Everything the renderer needs at now: R, the dent, the robot's collision shapes and the
  /// tool tip sphere at their current poses.
  void scene_state(SceneState& out) const;
  /// Renders the current state (scene_state() then Renderer::render()).
  void render(Renderer& renderer, std::uint64_t sequence, host::RgbdFrame& frame,
              FrameGroundTruth& truth) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Balloon balloon_;
  StepRecord last_;
  Eigen::Vector3d external_force_n_ = Eigen::Vector3d::Zero();
};

}  // namespace imp::sim
