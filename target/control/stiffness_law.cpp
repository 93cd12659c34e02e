#include "target/control/stiffness_law.hpp"

#include <cmath>
#include <span>

#include "shared/config/config.hpp"

namespace imp::control {

void bind(config::Section& section, StiffnessGains& gains) {
  section.numbers("translational_stiffness",
                  std::span<double>(gains.k_translation_n_per_m.data(), 3), {0.0, 5000.0}, "N/m",
                  "principal stiffnesses k_t along the desired frame's x, y (tangential to the "
                  "surface) and z (tool axis, inward normal)");
  section.numbers("rotational_stiffness", std::span<double>(gains.k_rotation_nm_per_rad.data(), 3),
                  {0.0, 50.0}, "N*m/rad",
                  "principal stiffnesses k_o about the desired frame's x, y and z (spin about the "
                  "tool axis)");
  section.numbers("translational_damping",
                  std::span<double>(gains.d_translation_n_s_per_m.data(), 3), {0.0, 500.0}, "N*s/m",
                  "translational damping along the desired frame's x, y and z");
  section.numbers("rotational_damping", std::span<double>(gains.d_rotation_nm_s_per_rad.data(), 3),
                  {0.0, 5.0}, "N*m*s/rad",
                  "rotational damping about the desired frame's x, y and z");
}

bool gains_valid(const StiffnessGains& gains) {
  for (const Eigen::Vector3d* v :
       {&gains.k_translation_n_per_m, &gains.k_rotation_nm_per_rad, &gains.d_translation_n_s_per_m,
        &gains.d_rotation_nm_s_per_rad}) {
    // Written so that NaN fails.
    if (!(v->minCoeff() >= 0.0) || !v->allFinite()) return false;
  }
  return true;
}

std::string_view to_string(LawStatus status) {
  switch (status) {
    case LawStatus::kOk:
      return "ok";
    case LawStatus::kNonFiniteInput:
      return "non-finite input";
    case LawStatus::kInvalidRotation:
      return "rotation not orthonormal";
    case LawStatus::kInvalidGains:
      return "negative or non-finite gain";
    case LawStatus::kRobotError:
      return "robot kinematics not available";
  }
  return "unknown";
}

namespace {

constexpr double kOrthonormalTolerance = 1e-6;

bool is_rotation(const Eigen::Matrix3d& R) {
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return error <= kOrthonormalTolerance && R.determinant() > 0.0;
}

/// Unit quaternion (η, ε) of q, or false for a zero or non-finite q.
bool unit_parts(const Eigen::Quaterniond& q, double& eta, Eigen::Vector3d& eps) {
  const double norm = q.coeffs().norm();
  if (!(norm > 1e-12) || !std::isfinite(norm)) return false;
  eta = q.w() / norm;
  eps = q.vec() / norm;
  return true;
}

LawStatus check_gains(const StiffnessGains& gains) {
  if (!gains.k_translation_n_per_m.allFinite() || !gains.k_rotation_nm_per_rad.allFinite() ||
      !gains.d_translation_n_s_per_m.allFinite() || !gains.d_rotation_nm_s_per_rad.allFinite()) {
    return LawStatus::kNonFiniteInput;
  }
  return gains_valid(gains) ? LawStatus::kOk : LawStatus::kInvalidGains;
}

}  // namespace

Eigen::Vector3d rotational_moment_e(const Eigen::Vector3d& k_rotation_nm_per_rad,
                                    const Eigen::Quaterniond& q_e_d) {
  double eta = 0.0;
  Eigen::Vector3d eps;
  if (!unit_parts(q_e_d, eta, eps)) return Eigen::Vector3d::Zero();
  // μᵉ = 2 Eᵀ K_o ε with Eᵀ = (η I − S(ε))ᵀ = η I + S(ε). Flipping the sign of (η, ε) flips both
  // Eᵀ and ε, so μᵉ is the same for q and −q.
  const Eigen::Vector3d k_eps = k_rotation_nm_per_rad.cwiseProduct(eps);
  return 2.0 * (eta * k_eps + eps.cross(k_eps));
}

double rotational_potential_j(const Eigen::Vector3d& k_rotation_nm_per_rad,
                              const Eigen::Quaterniond& q_e_d) {
  double eta = 0.0;
  Eigen::Vector3d eps;
  if (!unit_parts(q_e_d, eta, eps)) return 0.0;
  return 2.0 * eps.dot(k_rotation_nm_per_rad.cwiseProduct(eps));
}

LawStatus elastic_wrench(const StiffnessGains& gains, const Eigen::Isometry3d& T_base_e,
                         const Eigen::Isometry3d& T_base_d, ElasticWrench& out) {
  out = ElasticWrench{};
  if (!T_base_e.matrix().allFinite() || !T_base_d.matrix().allFinite()) {
    return LawStatus::kNonFiniteInput;
  }
  if (const LawStatus s = check_gains(gains); s != LawStatus::kOk) return s;
  const Eigen::Matrix3d R_e = T_base_e.linear();
  const Eigen::Matrix3d R_d = T_base_d.linear();
  if (!is_rotation(R_e) || !is_rotation(R_d)) return LawStatus::kInvalidRotation;

  const Eigen::Vector3d& k_t = gains.k_translation_n_per_m;
  const Eigen::Vector3d dp = T_base_d.translation() - T_base_e.translation();  // Δp, base frame
  // A_e Δp = R_e K_t R_eᵀ Δp and A_d Δp = R_d K_t R_dᵀ Δp: the spring's axes riding on Σe and Σd.
  const Eigen::Vector3d A_e_dp = R_e * k_t.cwiseProduct(R_e.transpose() * dp);
  const Eigen::Vector3d A_d_dp = R_d * k_t.cwiseProduct(R_d.transpose() * dp);
  const Eigen::Vector3d f = 0.5 * (A_e_dp + A_d_dp);
  out.coupling_moment_base_nm = 0.5 * dp.cross(A_e_dp);

  // Relative rotation Rᵉ_d = R_eᵀ R_d; Eigen's conversion is the robust (largest-diagonal) one.
  const Eigen::Quaterniond q_e_d(Eigen::Matrix3d(R_e.transpose() * R_d));
  const Eigen::Vector3d mu_o_e = rotational_moment_e(gains.k_rotation_nm_per_rad, q_e_d);

  out.h_base.head<3>() = f;
  out.h_base.tail<3>() = R_e * mu_o_e + out.coupling_moment_base_nm;
  out.potential_translation_j = 0.5 * dp.dot(f);  // ¼ Δpᵀ (A_e + A_d) Δp
  out.potential_rotation_j = rotational_potential_j(gains.k_rotation_nm_per_rad, q_e_d);
  if (!out.h_base.allFinite()) {  // only reachable with gains near DBL_MAX
    out = ElasticWrench{};
    return LawStatus::kNonFiniteInput;
  }
  return LawStatus::kOk;
}

Vector6 damping_wrench(const StiffnessGains& gains, const Eigen::Matrix3d& R_base_d,
                       const Vector6& v_e_base) {
  Vector6 h;
  h.head<3>() = -(R_base_d * gains.d_translation_n_s_per_m.cwiseProduct(R_base_d.transpose() *
                                                                        v_e_base.head<3>()));
  h.tail<3>() = -(R_base_d * gains.d_rotation_nm_s_per_rad.cwiseProduct(R_base_d.transpose() *
                                                                        v_e_base.tail<3>()));
  return h;
}

LawStatus stiffness_torques(const robot::RobotModel& model, const StiffnessGains& gains,
                            const robot::RobotWorkspace& ws, const JointVector& qdot_rad_s,
                            const Eigen::Isometry3d& T_base_d, const Vector6& v_d_base,
                            StiffnessOutput& out) {
  const auto n = static_cast<Eigen::Index>(model.num_joints());
  out.tau_nm.setZero(n);
  out.tau_gravity_nm.setZero(n);
  out.h_elastic_base.setZero();
  out.h_damping_base.setZero();
  out.v_e_base.setZero();
  out.T_base_e.setIdentity();
  out.potential_j = 0.0;
  if (!ws.kinematics_valid || !ws.jacobian_valid || !ws.gravity_valid ||
      ws.J_base_tool.cols() != n || ws.tau_gravity_nm.size() != n || qdot_rad_s.size() != n) {
    return LawStatus::kRobotError;
  }
  if (!qdot_rad_s.allFinite() || !v_d_base.allFinite()) return LawStatus::kNonFiniteInput;

  ElasticWrench elastic;
  const LawStatus status = elastic_wrench(gains, ws.T_base_tool, T_base_d, elastic);
  if (status != LawStatus::kOk) return status;

  const Vector6 v_e = ws.J_base_tool * qdot_rad_s;
  const Vector6 h_damping = damping_wrench(gains, T_base_d.linear(), v_e - v_d_base);
  // eq. (4) in joint space: τ = Jᵀ (h_Δ − K_D (v_e − v_d)) + g(q).
  out.tau_nm.noalias() = ws.J_base_tool.transpose() * (elastic.h_base + h_damping);
  out.tau_nm += ws.tau_gravity_nm;
  if (!out.tau_nm.allFinite()) {
    out.tau_nm.setZero(n);
    return LawStatus::kNonFiniteInput;
  }
  out.tau_gravity_nm = ws.tau_gravity_nm;
  out.h_elastic_base = elastic.h_base;
  out.h_damping_base = h_damping;
  out.v_e_base = v_e;
  out.T_base_e = ws.T_base_tool;
  out.potential_j = elastic.potential_j();
  return LawStatus::kOk;
}

LawStatus compute_stiffness_torques(const robot::RobotModel& model, const StiffnessGains& gains,
                                    const JointVector& q_rad, const JointVector& qdot_rad_s,
                                    const Eigen::Isometry3d& T_base_d, robot::RobotWorkspace& ws,
                                    StiffnessOutput& out) {
  const robot::RobotStatus fk = robot::forward_kinematics(model, q_rad, ws);
  if (fk == robot::RobotStatus::kOk) {
    (void)robot::geometric_jacobian(model, ws);  // cannot fail after kinematics succeeded
    (void)robot::gravity_torques(model, ws);
  }
  const LawStatus status = stiffness_torques(model, gains, ws, qdot_rad_s, T_base_d, out);
  if (fk == robot::RobotStatus::kNonFinite) return LawStatus::kNonFiniteInput;
  return status;
}

}  // namespace imp::control
