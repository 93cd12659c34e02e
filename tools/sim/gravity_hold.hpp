// Gravity compensation of the simulated arm from the target's own robot model (imp_robot):
// τ = g(q). A torque source for runs without a controller (the arm then stays where it starts,
// up to friction and integration error) and the reference of the gravity test.
#pragma once

#include <memory>
#include <span>
#include <string>

#include <Eigen/Core>

namespace imp::sim {

class GravityCompensation {
 public:
  /// Parses the URDF with the target's parser; throws std::runtime_error with its message.
  GravityCompensation(const std::string& urdf_path, const Eigen::Vector3d& gravity_base_m_s2);
  ~GravityCompensation();
  GravityCompensation(const GravityCompensation&) = delete;
  GravityCompensation& operator=(const GravityCompensation&) = delete;

  [[nodiscard]] std::size_t joint_count() const;
  /// g(q) [N·m] into tau_nm (same size as q). Throws std::runtime_error on a bad q.
  void torques(std::span<const double> q_rad, std::span<double> tau_nm);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::sim
