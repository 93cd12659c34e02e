#include "tools/sim/gravity_hold.hpp"

#include <stdexcept>

#include "target/robot/robot_model.hpp"

namespace imp::sim {

struct GravityCompensation::Impl {
  robot::RobotModel model;
  robot::RobotWorkspace ws;
  explicit Impl(const robot::RobotModel& m) : model(m), ws(model) {}
};

GravityCompensation::GravityCompensation(const std::string& urdf_path,
                                         const Eigen::Vector3d& gravity_base_m_s2) {
  robot::ParseOptions options;
  options.gravity_base_m_s2 = gravity_base_m_s2;
  robot::ParseResult parsed = robot::parse_urdf_file(urdf_path, options);
  if (!parsed.model) throw std::runtime_error(parsed.error);
  impl_ = std::make_unique<Impl>(*parsed.model);
}

GravityCompensation::~GravityCompensation() = default;

std::size_t GravityCompensation::joint_count() const { return impl_->model.num_joints(); }

void GravityCompensation::torques(std::span<const double> q_rad, std::span<double> tau_nm) {
  const std::size_t n = impl_->model.num_joints();
  if (q_rad.size() != n || tau_nm.size() != n) {
    throw std::runtime_error("gravity compensation: expected " + std::to_string(n) + " joints");
  }
  robot::JointVector q(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) q[static_cast<Eigen::Index>(j)] = q_rad[j];
  robot::RobotStatus st = robot::forward_kinematics(impl_->model, q, impl_->ws);
  if (st == robot::RobotStatus::kOk) st = robot::gravity_torques(impl_->model, impl_->ws);
  if (st != robot::RobotStatus::kOk) {
    throw std::runtime_error("gravity compensation failed: " + std::string(robot::to_string(st)));
  }
  for (std::size_t j = 0; j < n; ++j) {
    tau_nm[j] = impl_->ws.tau_gravity_nm[static_cast<Eigen::Index>(j)];
  }
}

}  // namespace imp::sim
