// Feed-forward of the arm's joint friction along the desired motion.
//
// A geared arm's joints resist motion with Coulomb friction f and viscous damping b (URDF
// <dynamics friction damping>). The stiffness law alone pays for them with a spring deflection:
// while Σd moves, the torques f·sign q̇ + b·q̇ the joints lose must come from the spring, so the
// tool trails Σd by the deflection that makes them, and that deflection flips whenever the
// motion reverses — on a breathing surface, a contact force that runs ahead of the surface's
// radius. The feed-forward adds those torques for the desired motion instead:
//
//   q̇_d = argmin ‖J q̇ − v_d‖² + λ² ‖q̇‖²        (damped least squares; J is 6 × n, n ≤ 6)
//   τ_f,j = s · (f_j · tanh(q̇_d,j / ω₀) + b_j · q̇_d,j)
//
// v_d is the desired twist the damping is relative to (zero when Σd is not following a plan,
// which makes τ_f zero), s a scale (1: the model's values; 0: off) and ω₀ the joint speed below
// which the friction's sign is smoothed, so that a desired motion that stops does not chatter.
// Using the desired rather than the measured velocity keeps the feed-forward from acting as
// negative damping. Pure, allocation-free, lock-free, exception-free.
#pragma once

#include "target/robot/robot_model.hpp"

namespace imp::control {

struct JointFrictionFeedForward {
  double scale = 1.0;                  ///< s: 1 the URDF's friction and damping, 0 off
  double velocity_scale_rad_s = 0.01;  ///< ω₀ of tanh(q̇_d / ω₀)
  double regularisation = 1e-3;        ///< λ of the damped least squares
};

/// τ_f for the desired twist v_d ([ṗ; ω], base frame, at the tool origin) at the configuration
/// whose Jacobian ws.J_base_tool holds. Returns zeros (size n) when the Jacobian is not valid,
/// anything is non-finite or scale is 0.
/// @note real-time safe.
[[nodiscard]] robot::JointVector joint_friction_torques(const robot::RobotModel& model,
                                                        const robot::RobotWorkspace& ws,
                                                        const robot::Vector6& v_d,
                                                        const JointFrictionFeedForward& options);

}  // namespace imp::control
