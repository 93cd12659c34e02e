// Geometrically consistent active stiffness (paper Sec. III-A, eq. 2–4; DESIGN.md section 5;
// Villani & De Schutter, "Force control", Springer Handbook of Robotics).
//
// Two rigid bodies, the end effector Σe = (p_e, R_e) and the desired frame Σd = (p_d, R_d), both
// in the robot base frame, are coupled by an ideal 6-DoF spring with the port-symmetric potential
//
//   V   = V_t + V_o
//   V_t = ¼ Δpᵀ (R_e K_t R_eᵀ + R_d K_t R_dᵀ) Δp,   Δp = p_d − p_e        (half of the spring's
//                                                                           axes ride on each body)
//   V_o = 2 εᵀ K_o ε,   (η, ε) the unit quaternion of Rᵉ_d = R_eᵀ R_d     (invariant under q → −q;
//                                                                           ε is the same in Σe,
//                                                                           Σd)
//
// with K_t = diag(k_tx, k_ty, k_tz) [N/m] and K_o = diag(k_ox, k_oy, k_oz) [N·m/rad] the
// principal stiffnesses along the desired frame's axes (z = tool axis = −surface normal). The
// wrench it applies to the end effector, h_Δ = [f; μ] (base frame, moment about p_e), is its
// negative gradient, δV = −(fᵀ δp_e + μᵀ δφ_e) for a small base-frame twist (δp_e, δφ_e) of Σe:
//
//   f = ½ (R_e K_t R_eᵀ + R_d K_t R_dᵀ) Δp        i.e. fᵉ = K′_Pt Δpᵉ, K′_Pt = ½ Rᵉ_d K_t Rᵈ_e + ½
//   K_t μ = R_e · 2 Eᵀ(η, ε) K_o ε + ½ Δp × (R_e K_t R_eᵀ Δp),   E = η I − S(ε)
//
// The second moment term is the coupling moment V_t puts on Σe when K_t is anisotropic. For a
// small displacement it reduces to eq. (3), hᵉ = diag(K_t, K_o) δxᵉ. Damping −K_D v_e acts with
// K_D diagonal along the desired frame's axes, and the joint torques are eq. (4) in joint space:
//
//   τ = Jᵀ (h_Δ − K_D v_e) + g(q)
//
// The damping may also be taken relative to a moving Σd, −K_D (v_e − v_d), with v_d the desired
// twist: the spring then holds its equilibrium on a moving target without the constant lag
// K_t⁻¹ K_D v_d that damping the absolute velocity leaves. v_d = 0 is eq. (4) exactly.
//
// (J is 6 × n; with the 5-DoF arm the wrench component the arm cannot produce is simply lost).
//
// All functions here are pure (no I/O), allocation-free, lock-free and exception-free; their
// outputs are finite whenever they return kOk, including at 180° relative rotations and at
// singular arm configurations.
#pragma once

#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "target/robot/robot_model.hpp"

namespace imp::config {
class Section;
}

namespace imp::control {

using robot::JointVector;
using robot::Vector6;

/// Gains of the stiffness law, all along the axes of the desired frame Σd (x, y tangential to the
/// surface, z the tool axis = the inward surface normal). Defaults suit the imp_arm5 URDF: the
/// damping gives a damping ratio of about 0.7–1 with its effective tool-tip mass (~0.4 kg) and
/// wrist inertia (~1e-4 kg·m²) while staying stable at the 200 Hz control rate.
struct StiffnessGains {
  /// Principal translational stiffnesses k_tx, k_ty, k_tz [N/m].
  Eigen::Vector3d k_translation_n_per_m{500.0, 500.0, 300.0};
  /// Principal rotational stiffnesses k_ox, k_oy, k_oz [N·m/rad]; low spin about the tool axis.
  Eigen::Vector3d k_rotation_nm_per_rad{3.0, 3.0, 0.3};
  /// Translational damping along the desired axes [N·s/m].
  Eigen::Vector3d d_translation_n_s_per_m{20.0, 20.0, 16.0};
  /// Rotational damping about the desired axes [N·m·s/rad].
  Eigen::Vector3d d_rotation_nm_s_per_rad{0.03, 0.03, 0.006};
};

/// Declares the gains' keys: translational_stiffness, rotational_stiffness, translational_damping,
/// rotational_damping (each [x, y, z] along the desired frame), with units and ranges.
void bind(config::Section& section, StiffnessGains& gains);

/// True when every gain is finite and ≥ 0.
[[nodiscard]] bool gains_valid(const StiffnessGains& gains);

enum class LawStatus : std::uint8_t {
  kOk,
  kNonFiniteInput,   ///< a pose, q, q̇ or gain is NaN/Inf (outputs are zero)
  kInvalidRotation,  ///< a rotation is not orthonormal within 1e-6 (outputs are zero)
  kInvalidGains,     ///< a gain is negative (outputs are zero)
  kRobotError,       ///< kinematics failed (wrong joint-vector size, say); outputs are zero
};
[[nodiscard]] std::string_view to_string(LawStatus status);

/// The spring's state for one pair of poses.
struct ElasticWrench {
  /// h_Δ = [f; μ] applied to the end effector, base frame, moment about p_e [N; N·m].
  Vector6 h_base = Vector6::Zero();
  /// The coupling moment ½ Δp × (R_e K_t R_eᵀ Δp), included in h_base [N·m].
  Eigen::Vector3d coupling_moment_base_nm = Eigen::Vector3d::Zero();
  double potential_translation_j = 0.0;  ///< V_t [J]
  double potential_rotation_j = 0.0;     ///< V_o [J]
  [[nodiscard]] double potential_j() const {
    return potential_translation_j + potential_rotation_j;
  }
};

/// eq. (2): the elastic wrench and potential of the spring between Σe and Σd.
/// Preconditions (checked): rotations orthonormal within 1e-6, everything finite, gains ≥ 0.
/// @note real-time safe.
[[nodiscard]] LawStatus elastic_wrench(const StiffnessGains& gains,
                                       const Eigen::Isometry3d& T_base_e,
                                       const Eigen::Isometry3d& T_base_d, ElasticWrench& out);

/// The rotational moment μᵉ = 2 Eᵀ(η, ε) K_o ε in Σe for the relative rotation q_e_d (Rᵉ_d); the
/// quaternion is normalised here and may have either sign (the result is the same for q and −q).
/// Returns zero for a zero or non-finite quaternion.
/// @note real-time safe.
[[nodiscard]] Eigen::Vector3d rotational_moment_e(const Eigen::Vector3d& k_rotation_nm_per_rad,
                                                  const Eigen::Quaterniond& q_e_d);
/// V_o = 2 εᵀ K_o ε for the (normalised) relative rotation q_e_d [J]. @note real-time safe.
[[nodiscard]] double rotational_potential_j(const Eigen::Vector3d& k_rotation_nm_per_rad,
                                            const Eigen::Quaterniond& q_e_d);

/// Damping wrench −K_D v with K_D = blockdiag(R_d D_t R_dᵀ, R_d D_o R_dᵀ), base frame; v is v_e,
/// or v_e − v_d when the desired frame moves.
/// @note real-time safe.
[[nodiscard]] Vector6 damping_wrench(const StiffnessGains& gains, const Eigen::Matrix3d& R_base_d,
                                     const Vector6& v_e_base);

/// Everything one control tick computes from the law.
struct StiffnessOutput {
  JointVector tau_nm;                        ///< τ = Jᵀ(h_Δ − K_D (v_e − v_d)) + g(q) [N·m]
  JointVector tau_gravity_nm;                ///< g(q) [N·m]
  Vector6 h_elastic_base = Vector6::Zero();  ///< h_Δ [N; N·m]
  Vector6 h_damping_base = Vector6::Zero();  ///< −K_D (v_e − v_d) [N; N·m]
  Vector6 v_e_base = Vector6::Zero();        ///< [ṗ_e; ω_e] = J q̇ [m/s; rad/s]
  Eigen::Isometry3d T_base_e = Eigen::Isometry3d::Identity();  ///< the measured tool pose
  double potential_j = 0.0;                                    ///< V at this tick [J]
};

/// Torques of eq. (4) from a workspace on which forward_kinematics(), geometric_jacobian() and
/// gravity_torques() have already succeeded for the current q (the controller may need the
/// kinematics for other purposes too). `v_d_base` is Σd's twist [ṗ_d; ω_d] (base frame) the
/// damping is taken relative to. On any error, out.tau_nm is all zeros (size n).
/// @note real-time safe.
[[nodiscard]] LawStatus stiffness_torques(const robot::RobotModel& model,
                                          const StiffnessGains& gains,
                                          const robot::RobotWorkspace& ws,
                                          const JointVector& qdot_rad_s,
                                          const Eigen::Isometry3d& T_base_d,
                                          const Vector6& v_d_base, StiffnessOutput& out);

/// stiffness_torques() for a desired frame at rest (v_d = 0): eq. (4) as written.
/// @note real-time safe.
[[nodiscard]] inline LawStatus stiffness_torques(const robot::RobotModel& model,
                                                 const StiffnessGains& gains,
                                                 const robot::RobotWorkspace& ws,
                                                 const JointVector& qdot_rad_s,
                                                 const Eigen::Isometry3d& T_base_d,
                                                 StiffnessOutput& out) {
  return stiffness_torques(model, gains, ws, qdot_rad_s, T_base_d, Vector6::Zero(), out);
}

/// The whole tick: forward kinematics, Jacobian and gravity on ws at q, then stiffness_torques().
/// Call once per 5 ms tick with a workspace constructed at configuration time.
/// @note real-time safe.
[[nodiscard]] LawStatus compute_stiffness_torques(const robot::RobotModel& model,
                                                  const StiffnessGains& gains,
                                                  const JointVector& q_rad,
                                                  const JointVector& qdot_rad_s,
                                                  const Eigen::Isometry3d& T_base_d,
                                                  robot::RobotWorkspace& ws, StiffnessOutput& out);

}  // namespace imp::control
