#include "target/control/joint_friction.hpp"

#include <cmath>

#include <Eigen/Cholesky>

namespace imp::control {

robot::JointVector joint_friction_torques(const robot::RobotModel& model,
                                          const robot::RobotWorkspace& ws,
                                          const robot::Vector6& v_d,
                                          const JointFrictionFeedForward& options) {
  const auto n = static_cast<Eigen::Index>(model.num_joints());
  robot::JointVector tau = robot::JointVector::Zero(n);
  const double w0 = options.velocity_scale_rad_s;
  const double lambda = options.regularisation;
  const bool options_valid = std::isfinite(options.scale) && options.scale != 0.0 &&
                             std::isfinite(w0) && w0 > 0.0 && std::isfinite(lambda) &&
                             lambda > 0.0;
  if (!options_valid || !ws.jacobian_valid || ws.J_base_tool.cols() != n || !v_d.allFinite() ||
      v_d.isZero(0.0)) {
    return tau;
  }
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                               robot::kMaxJoints, robot::kMaxJoints>;
  const robot::Jacobian& J = ws.J_base_tool;
  Square A = J.transpose() * J;
  A.diagonal().array() += lambda * lambda;
  const robot::JointVector b = J.transpose() * v_d;
  // JᵀJ + λ²I is symmetric positive definite: Cholesky, in place on the fixed-capacity matrix.
  const Eigen::LLT<Eigen::Ref<Square>> llt(A);
  if (llt.info() != Eigen::Success) return tau;
  const robot::JointVector qd = llt.solve(b);
  if (!qd.allFinite()) return tau;
  for (Eigen::Index j = 0; j < n; ++j) {
    const robot::JointDynamics& d = model.dynamics(static_cast<std::size_t>(j));
    tau[j] = options.scale *
             (d.friction_nm * std::tanh(qd[j] / w0) + d.damping_nm_s_per_rad * qd[j]);
  }
  return tau;
}

}  // namespace imp::control
