// The geometrically consistent stiffness law (eq. 2–4): small-displacement limit, principal-axis
// behaviour, antipodal invariance, the wrench as the potential's gradient, zero work around
// closed loops, port symmetry (reaction), passivity with damping, and finite outputs at
// singular arm configurations and 180° rotations.
#include "target/control/stiffness_law.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "shared/config/config.hpp"
#include "tests/target/robot/arm_fixture.hpp"

namespace imp::control {
namespace {

using test::exp_so3;
using test::log_so3;

/// Clearly anisotropic gains, so that the coupling moment and the frame of K_t matter.
StiffnessGains anisotropic_gains() {
  StiffnessGains g;
  g.k_translation_n_per_m = {600.0, 250.0, 90.0};
  g.k_rotation_nm_per_rad = {4.0, 1.5, 0.4};
  g.d_translation_n_s_per_m = {15.0, 9.0, 4.0};
  g.d_rotation_nm_s_per_rad = {0.05, 0.03, 0.01};
  return g;
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

Eigen::Isometry3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

Eigen::Isometry3d random_pose(std::mt19937& rng, double extent_m) {
  std::uniform_real_distribution<double> u(-extent_m, extent_m);
  return pose(random_rotation(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)));
}

ElasticWrench spring(const StiffnessGains& g, const Eigen::Isometry3d& T_e,
                     const Eigen::Isometry3d& T_d) {
  ElasticWrench w;
  EXPECT_EQ(elastic_wrench(g, T_e, T_d, w), LawStatus::kOk);
  return w;
}

double potential(const StiffnessGains& g, const Eigen::Isometry3d& T_e,
                 const Eigen::Isometry3d& T_d) {
  return spring(g, T_e, T_d).potential_j();
}

/// Σe moved by a base-frame twist (δp, δφ): p + δp, exp(S(δφ)) R.
Eigen::Isometry3d moved(const Eigen::Isometry3d& T, const Vector6& delta) {
  return pose(exp_so3(delta.tail<3>()) * T.linear(), T.translation() + delta.head<3>());
}

/// −∂V/∂(twist of the frame picked by `move_e`), central differences.
Vector6 negative_gradient(const StiffnessGains& g, const Eigen::Isometry3d& T_e,
                          const Eigen::Isometry3d& T_d, bool move_e) {
  constexpr double kH = 1e-6;
  Vector6 grad;
  for (int i = 0; i < 6; ++i) {
    Vector6 delta = Vector6::Zero();
    delta[i] = kH;
    const double vp = move_e ? potential(g, moved(T_e, delta), T_d)
                             : potential(g, T_e, moved(T_d, delta));
    const double vm = move_e ? potential(g, moved(T_e, -delta), T_d)
                             : potential(g, T_e, moved(T_d, -delta));
    grad[i] = -(vp - vm) / (2 * kH);
  }
  return grad;
}

// ---- the spring --------------------------------------------------------------------------------

TEST(StiffnessLaw, ReducesToKpTimesTheTwistDisplacementForSmallDisplacements) {
  // eq. (3): hᵉ = diag(K_t, K_o) δxᵉ with δxᵉ = [R_eᵀ(p_d − p_e); log(R_eᵀ R_d)].
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d T_e = random_pose(rng, 0.3);
    // The remainder is second order, (k_t / k_o)·δ relative in the moment (the coupling moment),
    // so δ = 1e-7 leaves it well below the 1e-4 checked.
    const Eigen::Vector3d dp_e = 1e-7 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Vector3d dtheta_e = 1e-7 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Isometry3d T_d =
        pose(T_e.linear() * exp_so3(dtheta_e), T_e.translation() + T_e.linear() * dp_e);
    const ElasticWrench w = spring(g, T_e, T_d);
    const Eigen::Matrix3d R_eT = T_e.linear().transpose();
    const Eigen::Vector3d f_e = R_eT * w.h_base.head<3>();
    const Eigen::Vector3d mu_e = R_eT * w.h_base.tail<3>();
    const Eigen::Vector3d f_expected = g.k_translation_n_per_m.cwiseProduct(dp_e);
    const Eigen::Vector3d mu_expected = g.k_rotation_nm_per_rad.cwiseProduct(dtheta_e);
    EXPECT_LT((f_e - f_expected).norm(), 1e-4 * f_expected.norm()) << trial;
    EXPECT_LT((mu_e - mu_expected).norm(), 1e-4 * mu_expected.norm()) << trial;
  }
}

TEST(StiffnessLaw, RotationAboutAPrincipalAxisGivesKTimesSinThetaAboutThatAxis) {
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(5);
  const Eigen::Isometry3d T_e = random_pose(rng, 0.2);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double theta : {0.3, 1.0, 2.0, 3.0, 3.5, -2.5}) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
      const Eigen::Isometry3d T_d = pose(
          T_e.linear() * Eigen::AngleAxisd(theta, e).toRotationMatrix(), T_e.translation());
      const ElasticWrench w = spring(g, T_e, T_d);
      const Eigen::Vector3d mu_e = T_e.linear().transpose() * w.h_base.tail<3>();
      const double k = g.k_rotation_nm_per_rad[axis];
      EXPECT_NEAR((mu_e - k * std::sin(theta) * e).norm(), 0.0, 1e-12) << axis << " " << theta;
      EXPECT_NEAR(w.h_base.head<3>().norm(), 0.0, 1e-15);
      // V_o = 2 k sin²(θ/2) = k (1 − cos θ).
      EXPECT_NEAR(w.potential_rotation_j, k * (1.0 - std::cos(theta)), 1e-12);
    }
  }
}

TEST(StiffnessLaw, TorqueIsAntipodallyInvariant) {
  const Eigen::Vector3d k = anisotropic_gains().k_rotation_nm_per_rad;
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
    const Eigen::Vector3d mu = rotational_moment_e(k, q);
    EXPECT_GT(mu.norm(), 1e-3);
    EXPECT_NEAR((mu - rotational_moment_e(k, minus_q)).norm(), 0.0, 1e-14);
    EXPECT_NEAR(rotational_potential_j(k, q), rotational_potential_j(k, minus_q), 1e-14);
    // A non-unit quaternion is normalised first.
    const Eigen::Quaterniond scaled(3.0 * q.w(), 3.0 * q.x(), 3.0 * q.y(), 3.0 * q.z());
    EXPECT_NEAR((mu - rotational_moment_e(k, scaled)).norm(), 0.0, 1e-14);
  }
  // Through η = 0 (relative angle π about a generic axis) the wrench from rotation matrices is
  // continuous although the quaternion the conversion picks changes sign there.
  const StiffnessGains g = anisotropic_gains();
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Isometry3d T_e = pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d mu_below =
      spring(g, T_e,
             pose(Eigen::AngleAxisd(std::numbers::pi - 1e-7, axis).toRotationMatrix(),
                  Eigen::Vector3d::Zero()))
          .h_base.tail<3>();
  const Eigen::Vector3d mu_above =
      spring(g, T_e,
             pose(Eigen::AngleAxisd(std::numbers::pi + 1e-7, axis).toRotationMatrix(),
                  Eigen::Vector3d::Zero()))
          .h_base.tail<3>();
  EXPECT_GT(mu_below.norm(), 0.1);  // anisotropic K_o: no equilibrium at π about this axis
  EXPECT_LT((mu_below - mu_above).norm(), 1e-5);
  EXPECT_EQ(rotational_moment_e(g.k_rotation_nm_per_rad, Eigen::Quaterniond(0, 0, 0, 0)),
            Eigen::Vector3d::Zero());
}

TEST(StiffnessLaw, WrenchIsTheNegativeGradientOfThePotential) {
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(13);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Isometry3d T_e = random_pose(rng, 0.2);
    const Eigen::Isometry3d T_d = random_pose(rng, 0.2);  // large displacements, any rotation
    const Vector6 h = spring(g, T_e, T_d).h_base;
    const Vector6 fd = negative_gradient(g, T_e, T_d, true);
    worst = std::max(worst, (h - fd).norm() / h.norm());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(StiffnessLaw, WithoutTheCouplingMomentTheWrenchIsNotAGradient) {
  // Guards the previous test: dropping ½ Δp × (R_e K_t R_eᵀ Δp) is detected.
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(13);
  const Eigen::Isometry3d T_e = random_pose(rng, 0.2);
  const Eigen::Isometry3d T_d = random_pose(rng, 0.2);
  const ElasticWrench w = spring(g, T_e, T_d);
  Vector6 h = w.h_base;
  h.tail<3>() -= w.coupling_moment_base_nm;
  EXPECT_GT((h - negative_gradient(g, T_e, T_d, true)).norm() / h.norm(), 1e-3);
}

TEST(StiffnessLaw, SwappingTheFramesGivesTheReactionWrench) {
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(17);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Isometry3d T_e = random_pose(rng, 0.2);
    const Eigen::Isometry3d T_d = random_pose(rng, 0.2);
    const ElasticWrench on_e = spring(g, T_e, T_d);
    const ElasticWrench on_d = spring(g, T_d, T_e);
    const Eigen::Vector3d dp = T_d.translation() - T_e.translation();
    const Eigen::Vector3d f_e = on_e.h_base.head<3>();
    const double scale = on_e.h_base.norm();
    // Port symmetry: same energy, opposite forces, and the moments balance about a common point:
    // μ_d = −μ_e + Δp × f_e.
    EXPECT_NEAR(on_d.potential_j(), on_e.potential_j(), 1e-12 * on_e.potential_j());
    EXPECT_LT((on_d.h_base.head<3>() + f_e).norm(), 1e-12 * scale);
    EXPECT_LT((on_d.h_base.tail<3>() - (-on_e.h_base.tail<3>() + dp.cross(f_e))).norm(),
              1e-12 * scale);
    // And the wrench on Σd is the negative gradient with respect to Σd's own twist.
    EXPECT_LT((on_d.h_base - negative_gradient(g, T_e, T_d, false)).norm(), 1e-6 * scale);
  }
}

/// Work done by the spring on Σe along a closed loop of poses, with Σd fixed; `drop_coupling`
/// leaves out the coupling moment. Returns {work, Σ|increment|}.
std::pair<double, double> loop_work(const StiffnessGains& g, bool drop_coupling) {
  const Eigen::Isometry3d T_d =
      pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
           Eigen::Vector3d(0.26, 0.025, 0.18));
  const Eigen::Vector3d a(0.06, -0.02, 0.03);
  const Eigen::Vector3d b(-0.01, 0.05, 0.04);
  const Eigen::Vector3d w1(0.8, 0.2, -0.5);
  const Eigen::Vector3d w2(-0.3, 0.9, 0.6);
  auto path = [&](double s) {
    const double c = std::cos(2 * std::numbers::pi * s);
    const double sn = std::sin(2 * std::numbers::pi * s);
    return pose(exp_so3(w1 * sn + w2 * (1 - c)) * T_d.linear(),
                T_d.translation() + a * (c - 1.0) + b * sn + Eigen::Vector3d(0.02, 0, 0));
  };
  constexpr int kSteps = 4000;
  double work = 0.0;
  double gross = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const Eigen::Isometry3d T0 = path(static_cast<double>(k) / kSteps);
    const Eigen::Isometry3d T1 = path(static_cast<double>(k + 1) / kSteps);
    Vector6 dx;
    dx.head<3>() = T1.translation() - T0.translation();
    dx.tail<3>() = log_so3(T1.linear() * T0.linear().transpose());
    // Wrench at the middle of the increment.
    const Eigen::Isometry3d Tm = moved(T0, 0.5 * dx);
    const ElasticWrench w = spring(g, Tm, T_d);
    Vector6 h = w.h_base;
    if (drop_coupling) h.tail<3>() -= w.coupling_moment_base_nm;
    work += h.dot(dx);
    gross += std::abs(h.dot(dx));
  }
  return {work, gross};
}

TEST(StiffnessLaw, WorkAroundAClosedLoopOfPosesIsZero) {
  const StiffnessGains g = anisotropic_gains();
  const auto [work, gross] = loop_work(g, false);
  EXPECT_GT(gross, 0.5);  // the loop does stretch the spring: ~1 J in and out
  EXPECT_LT(std::abs(work), 1e-6 * gross);
  const auto [bad_work, bad_gross] = loop_work(g, true);
  EXPECT_GT(std::abs(bad_work), 1e-3 * bad_gross);  // the test can fail
}

// ---- passivity: a free rigid body under the law -------------------------------------------------

struct Body {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;  // orientation of Σe in the base frame
  Eigen::Vector3d v;     // ṗ, base frame
  Eigen::Vector3d w_b;   // angular velocity, body frame
};

struct Rate {
  Eigen::Vector3d p_dot, v_dot, w_b_dot;
  Eigen::Vector4d q_dot;  // (w, x, y, z)
};

constexpr double kMass = 0.5;
const Eigen::Vector3d kInertia(1e-3, 2e-3, 1.5e-3);

Body advance(const Body& b, const Rate& r, double dt) {
  Body out;
  out.p = b.p + dt * r.p_dot;
  out.v = b.v + dt * r.v_dot;
  out.w_b = b.w_b + dt * r.w_b_dot;
  out.q = Eigen::Quaterniond(b.q.w() + dt * r.q_dot[0], b.q.x() + dt * r.q_dot[1],
                             b.q.y() + dt * r.q_dot[2], b.q.z() + dt * r.q_dot[3]);
  return out;
}

Rate rate(const StiffnessGains& g, const Eigen::Isometry3d& T_d, const Body& b,
          bool drop_coupling) {
  const Eigen::Quaterniond qn = b.q.normalized();
  const Eigen::Matrix3d R = qn.toRotationMatrix();
  const ElasticWrench w = spring(g, pose(R, b.p), T_d);
  Vector6 v_e;
  v_e << b.v, R * b.w_b;
  Vector6 h = w.h_base + damping_wrench(g, T_d.linear(), v_e);
  if (drop_coupling) h.tail<3>() -= w.coupling_moment_base_nm;
  Rate r;
  r.p_dot = b.v;
  r.v_dot = h.head<3>() / kMass;
  const Eigen::Vector3d mu_b = R.transpose() * h.tail<3>();
  r.w_b_dot = (mu_b - b.w_b.cross(kInertia.cwiseProduct(b.w_b))).cwiseQuotient(kInertia);
  const Eigen::Quaterniond dq = b.q * Eigen::Quaterniond(0.0, b.w_b.x(), b.w_b.y(), b.w_b.z());
  r.q_dot = 0.5 * Eigen::Vector4d(dq.w(), dq.x(), dq.y(), dq.z());
  return r;
}

double energy(const StiffnessGains& g, const Eigen::Isometry3d& T_d, const Body& b) {
  const Eigen::Matrix3d R = b.q.normalized().toRotationMatrix();
  return 0.5 * kMass * b.v.squaredNorm() + 0.5 * b.w_b.dot(kInertia.cwiseProduct(b.w_b)) +
         potential(g, pose(R, b.p), T_d);
}

/// RK4 for `seconds` at step dt; returns {initial, final, largest one-step increase} energies.
std::array<double, 3> simulate(const StiffnessGains& g, bool drop_coupling, double seconds) {
  const Eigen::Isometry3d T_d =
      pose(Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.2, -1, 0.4).normalized()).toRotationMatrix(),
           Eigen::Vector3d(0.3, 0.0, 0.2));
  Body b{Eigen::Vector3d(0.36, -0.04, 0.25),
         Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())),
         Eigen::Vector3d(0.2, 0.1, -0.3), Eigen::Vector3d(2.0, -1.0, 3.0)};
  constexpr double kDt = 1e-4;
  const double e0 = energy(g, T_d, b);
  double e_prev = e0;
  double worst_increase = -std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(seconds / kDt);
  for (int k = 0; k < steps; ++k) {
    const Rate k1 = rate(g, T_d, b, drop_coupling);
    const Rate k2 = rate(g, T_d, advance(b, k1, kDt / 2), drop_coupling);
    const Rate k3 = rate(g, T_d, advance(b, k2, kDt / 2), drop_coupling);
    const Rate k4 = rate(g, T_d, advance(b, k3, kDt), drop_coupling);
    Rate sum;
    sum.p_dot = (k1.p_dot + 2 * k2.p_dot + 2 * k3.p_dot + k4.p_dot) / 6;
    sum.v_dot = (k1.v_dot + 2 * k2.v_dot + 2 * k3.v_dot + k4.v_dot) / 6;
    sum.w_b_dot = (k1.w_b_dot + 2 * k2.w_b_dot + 2 * k3.w_b_dot + k4.w_b_dot) / 6;
    sum.q_dot = (k1.q_dot + 2 * k2.q_dot + 2 * k3.q_dot + k4.q_dot) / 6;
    b = advance(b, sum, kDt);
    b.q.normalize();
    const double e = energy(g, T_d, b);
    worst_increase = std::max(worst_increase, e - e_prev);
    e_prev = e;
  }
  return {e0, e_prev, worst_increase};
}

TEST(StiffnessLaw, DampedFreeMotionNeverGainsEnergy) {
  const auto [e0, e_end, worst_increase] = simulate(anisotropic_gains(), false, 1.0);
  EXPECT_GT(e0, 0.5);
  EXPECT_LT(worst_increase, 1e-12 * e0);  // potential + kinetic energy never increases
  EXPECT_LT(e_end, 0.05 * e0);            // and the damping does dissipate it
}

TEST(StiffnessLaw, UndampedFreeMotionConservesEnergyOnlyWithTheCouplingMoment) {
  StiffnessGains g = anisotropic_gains();
  g.d_translation_n_s_per_m.setZero();
  g.d_rotation_nm_s_per_rad.setZero();
  const auto [e0, e_end, worst_increase] = simulate(g, false, 0.5);
  EXPECT_LT(std::abs(e_end - e0), 1e-8 * e0);
  const auto [bad_e0, bad_end, bad_increase] = simulate(g, true, 0.5);
  EXPECT_GT(std::abs(bad_end - bad_e0), 1e-3 * bad_e0);
  (void)worst_increase;
  (void)bad_increase;
}

// ---- on the arm ---------------------------------------------------------------------------------

class StiffnessOnArm : public ::testing::Test {
 protected:
  void SetUp() override {
    robot::ParseResult r = robot::parse_urdf_file(test::arm_urdf_path());
    ASSERT_TRUE(r.model.has_value()) << r.error;
    model_ = *r.model;
  }
  static robot::JointVector joints(std::initializer_list<double> values) {
    robot::JointVector q(static_cast<Eigen::Index>(values.size()));
    Eigen::Index i = 0;
    for (double v : values) q[i++] = v;
    return q;
  }
  robot::RobotModel model_;
};

TEST_F(StiffnessOnArm, TorquesAreJacobianTransposeOfTheWrenchPlusGravity) {
  robot::RobotWorkspace ws(model_);
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(23);
  for (int trial = 0; trial < 50; ++trial) {
    const robot::JointVector q = test::random_joints(model_, rng);
    const robot::JointVector qdot = test::random_joints(model_, rng);
    const Eigen::Isometry3d T_d = random_pose(rng, 0.3);
    StiffnessOutput out;
    ASSERT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_d, ws, out), LawStatus::kOk);
    // Independently: τ·q̇ is the power of the wrench on the tool twist plus gravity's.
    const Vector6 v_e = ws.J_base_tool * qdot;
    const double power = out.tau_nm.dot(qdot);
    const double expected = (out.h_elastic_base + out.h_damping_base).dot(v_e) +
                            ws.tau_gravity_nm.dot(qdot);
    EXPECT_NEAR(power, expected, 1e-9 * (1 + std::abs(power)));
    EXPECT_NEAR((out.v_e_base - v_e).norm(), 0.0, 1e-14);
    // Damping opposes the tool's motion.
    EXPECT_LT(out.h_damping_base.dot(v_e), 0.0);
    const ElasticWrench w = spring(g, ws.T_base_tool, T_d);
    EXPECT_NEAR((out.h_elastic_base - w.h_base).norm(), 0.0, 1e-12);
    EXPECT_NEAR(out.potential_j, w.potential_j(), 1e-12);
  }
}

TEST_F(StiffnessOnArm, DampingIsRelativeToTheDesiredTwist) {
  robot::RobotWorkspace ws(model_);
  const StiffnessGains g = anisotropic_gains();
  std::mt19937 rng(29);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const robot::JointVector q = test::random_joints(model_, rng);
    const robot::JointVector qdot = test::random_joints(model_, rng);
    const Eigen::Isometry3d T_d = random_pose(rng, 0.3);
    StiffnessOutput at_rest, moving, matched;
    ASSERT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_d, ws, at_rest), LawStatus::kOk);
    Vector6 v_d;
    for (Eigen::Index i = 0; i < 6; ++i) v_d[i] = 0.1 * unit(rng);
    ASSERT_EQ(stiffness_torques(model_, g, ws, qdot, T_d, v_d, moving), LawStatus::kOk);
    // −K_D (v_e − v_d) = −K_D v_e + K_D v_d: the at-rest damping plus the damping of −v_d.
    const Vector6 expected = at_rest.h_damping_base - damping_wrench(g, T_d.linear(), v_d);
    EXPECT_NEAR((moving.h_damping_base - expected).norm(), 0.0, 1e-12);
    EXPECT_TRUE(moving.h_elastic_base == at_rest.h_elastic_base);
    const robot::JointVector tau =
        ws.J_base_tool.transpose() * (moving.h_elastic_base + expected) + ws.tau_gravity_nm;
    EXPECT_NEAR((moving.tau_nm - tau).norm(), 0.0, 1e-9);
    // A tool moving with Σd feels no damping at all.
    ASSERT_EQ(stiffness_torques(model_, g, ws, qdot, T_d, ws.J_base_tool * qdot, matched),
              LawStatus::kOk);
    EXPECT_NEAR(matched.h_damping_base.norm(), 0.0, 1e-12);
  }
  // A non-finite desired twist is refused with zero torques.
  Vector6 bad = Vector6::Zero();
  bad[4] = std::numeric_limits<double>::infinity();
  StiffnessOutput out;
  EXPECT_EQ(stiffness_torques(model_, g, ws, test::random_joints(model_, rng),
                              Eigen::Isometry3d::Identity(), bad, out),
            LawStatus::kNonFiniteInput);
  EXPECT_EQ(out.tau_nm.norm(), 0.0);
}

TEST_F(StiffnessOnArm, TorquesAreFiniteAtSingularConfigurationsAndHalfTurns) {
  const StiffnessGains g = anisotropic_gains();
  robot::RobotWorkspace ws(model_);
  // The straight line shoulder → elbow leans atan(0.03 / 0.20) forward of the upper arm, so the
  // forearm continues it at elbow = −(π/2 − atan(0.15)).
  const double stretched = -(std::numbers::pi / 2 - std::atan(0.15));
  const robot::JointVector singular[] = {
      joints({0, 0, 0, 0, 0}),                          // q = 0
      joints({0.4, 0.2, stretched, 0.3, 1.0}),          // stretched arm
      joints({0.4, 0.2, stretched, 0.0, 0.0}),          // stretched, wrist aligned
      joints({-1.0, 0.7, -0.4, 0.0, 0.0}),              // wrist aligned with the forearm
      joints({2.6, 1.9, 1.9, 2.0, 2.6}),                // every joint on its upper limit
  };
  const Eigen::Isometry3d flips[] = {
      pose(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix(),
           Eigen::Vector3d(0.26, 0.025, 0.18)),
      pose(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d(1, 1, 0).normalized())
               .toRotationMatrix(),
           Eigen::Vector3d(0.0, 0.0, 0.5)),
      pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.32, 0.0, 0.252)),
  };
  for (const robot::JointVector& q : singular) {
    for (const Eigen::Isometry3d& flip : flips) {
      for (const bool relative : {false, true}) {
        ASSERT_EQ(robot::forward_kinematics(model_, q, ws), robot::RobotStatus::kOk);
        // A desired frame rotated by exactly π from the tool, or an absolute one.
        const Eigen::Isometry3d T_d = relative ? ws.T_base_tool * flip : flip;
        StiffnessOutput out;
        const robot::JointVector qdot = joints({0.5, -0.5, 1.0, -1.0, 2.0});
        ASSERT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_d, ws, out), LawStatus::kOk);
        EXPECT_TRUE(out.tau_nm.allFinite());
        EXPECT_TRUE(out.h_elastic_base.allFinite());
        EXPECT_TRUE(std::isfinite(out.potential_j));
        EXPECT_EQ(out.tau_nm.size(), 5);
        EXPECT_LT(out.tau_nm.cwiseAbs().maxCoeff(), 1e3);
      }
    }
  }
  // The 5-DoF Jacobian is rank-deficient when stretched with the wrist aligned; nothing inverts it.
  ASSERT_EQ(robot::forward_kinematics(model_, singular[2], ws), robot::RobotStatus::kOk);
  ASSERT_EQ(robot::geometric_jacobian(model_, ws), robot::RobotStatus::kOk);
  // σ₅/σ₁ ≤ √(d_min/d_max) for the pivots d of JᵀJ's pivoted LDLᵀ (the last pivot is at least
  // σ₅², the first at most σ₁²); an SVD would cost this file 10 s of compile time.
  const Eigen::MatrixXd jtj = ws.J_base_tool.transpose() * ws.J_base_tool;
  const Eigen::VectorXd d = jtj.ldlt().vectorD().cwiseAbs();
  ASSERT_EQ(d.size(), 5);
  ASSERT_GT(d.maxCoeff(), 0.0);
  EXPECT_LT(std::sqrt(d.minCoeff() / d.maxCoeff()), 1e-6);
}

TEST_F(StiffnessOnArm, RejectsBadInputsWithZeroTorques) {
  const StiffnessGains g = anisotropic_gains();
  robot::RobotWorkspace ws(model_);
  const robot::JointVector q = joints({0.1, 0.2, -0.3, 1.2, 0.1});
  const robot::JointVector qdot = robot::JointVector::Zero(5);
  const Eigen::Isometry3d T_d = pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0.2));
  StiffnessOutput out;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  robot::JointVector q_nan = q;
  q_nan[1] = nan;
  EXPECT_EQ(compute_stiffness_torques(model_, g, q_nan, qdot, T_d, ws, out),
            LawStatus::kNonFiniteInput);
  EXPECT_EQ(out.tau_nm, robot::JointVector::Zero(5));

  robot::JointVector qdot_inf = qdot;
  qdot_inf[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(compute_stiffness_torques(model_, g, q, qdot_inf, T_d, ws, out),
            LawStatus::kNonFiniteInput);
  EXPECT_EQ(out.tau_nm, robot::JointVector::Zero(5));

  Eigen::Isometry3d T_bad = T_d;
  T_bad.translation().x() = nan;
  EXPECT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_bad, ws, out),
            LawStatus::kNonFiniteInput);
  T_bad = T_d;
  T_bad.linear() *= 1.01;  // not a rotation
  EXPECT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_bad, ws, out),
            LawStatus::kInvalidRotation);
  T_bad.linear() = -Eigen::Matrix3d::Identity();  // a reflection
  EXPECT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_bad, ws, out),
            LawStatus::kInvalidRotation);
  EXPECT_EQ(out.tau_nm, robot::JointVector::Zero(5));

  StiffnessGains negative = g;
  negative.k_translation_n_per_m.x() = -1.0;
  EXPECT_EQ(compute_stiffness_torques(model_, negative, q, qdot, T_d, ws, out),
            LawStatus::kInvalidGains);
  EXPECT_EQ(compute_stiffness_torques(model_, g, joints({0, 0, 0}), qdot, T_d, ws, out),
            LawStatus::kRobotError);
  EXPECT_EQ(compute_stiffness_torques(model_, g, q, joints({0, 0}), T_d, ws, out),
            LawStatus::kRobotError);
  // A workspace whose kinematics are stale is refused by the split entry point.
  robot::RobotWorkspace fresh(model_);
  EXPECT_EQ(stiffness_torques(model_, g, fresh, qdot, T_d, out), LawStatus::kRobotError);
  // And a good call after all that works.
  EXPECT_EQ(compute_stiffness_torques(model_, g, q, qdot, T_d, ws, out), LawStatus::kOk);
  EXPECT_GT(out.tau_nm.norm(), 0.1);
}

// ---- configuration ------------------------------------------------------------------------------

TEST(StiffnessGains, DefaultsAreValidSoftestAlongTheToolAxisAndSpinAndBindFromToml) {
  const StiffnessGains defaults;
  EXPECT_TRUE(gains_valid(defaults));
  EXPECT_LT(defaults.k_translation_n_per_m.z(), defaults.k_translation_n_per_m.x());
  EXPECT_LT(defaults.k_rotation_nm_per_rad.z(), 0.2 * defaults.k_rotation_nm_per_rad.x());

  StiffnessGains g;
  config::load_string(
      "translational_stiffness = [400.0, 410.0, 200.0]\n"
      "rotational_stiffness = [2.0, 2.5, 0.2]\n"
      "translational_damping = [10.0, 11.0, 12.0]\n"
      "rotational_damping = [0.02, 0.021, 0.005]\n",
      "gains.toml", [&](config::Section& s) { bind(s, g); });
  EXPECT_EQ(g.k_translation_n_per_m, Eigen::Vector3d(400.0, 410.0, 200.0));
  EXPECT_EQ(g.k_rotation_nm_per_rad, Eigen::Vector3d(2.0, 2.5, 0.2));
  EXPECT_EQ(g.d_translation_n_s_per_m, Eigen::Vector3d(10.0, 11.0, 12.0));
  EXPECT_EQ(g.d_rotation_nm_s_per_rad, Eigen::Vector3d(0.02, 0.021, 0.005));

  StiffnessGains h;
  try {
    config::load_string("rotational_stiffness = [2.0, -1.0, 0.2]\n", "gains.toml",
                        [&](config::Section& s) { bind(s, h); });
    ADD_FAILURE() << "a negative stiffness was accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("gains.toml"), std::string::npos) << what;
    EXPECT_NE(what.find("rotational_stiffness"), std::string::npos) << what;
  }
  const std::string toml = config::to_toml([&](config::Section& s) { bind(s, h); });
  EXPECT_NE(toml.find("translational_stiffness"), std::string::npos) << toml;
  EXPECT_NE(toml.find("N/m"), std::string::npos) << toml;
}

}  // namespace
}  // namespace imp::control
