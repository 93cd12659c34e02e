// The joint friction feed-forward: the desired joint velocity is the one that produces the
// desired twist, the torques are the URDF's friction and damping on it, and every degenerate
// input gives zeros rather than a wrong torque.
#include "target/control/joint_friction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>

#include "tests/target/robot/arm_fixture.hpp"

namespace imp::control {
namespace {

class JointFriction : public ::testing::Test {
 protected:
  void SetUp() override {
    robot::ParseResult r = robot::parse_urdf_file(test::arm_urdf_path());
    ASSERT_TRUE(r.model.has_value()) << r.error;
    model_ = *r.model;
  }
  /// The workspace at q with its Jacobian.
  robot::RobotWorkspace at(const robot::JointVector& q) const {
    robot::RobotWorkspace ws(model_);
    EXPECT_EQ(robot::forward_kinematics(model_, q, ws), robot::RobotStatus::kOk);
    EXPECT_EQ(robot::geometric_jacobian(model_, ws), robot::RobotStatus::kOk);
    return ws;
  }
  robot::RobotModel model_;
};

TEST_F(JointFriction, ModelHasFrictionToCompensate) {
  // The test below is only meaningful if the URDF declares friction and damping.
  for (std::size_t j = 0; j < model_.num_joints(); ++j) {
    EXPECT_GT(model_.dynamics(j).friction_nm, 0.0) << "joint " << j;
    EXPECT_GT(model_.dynamics(j).damping_nm_s_per_rad, 0.0) << "joint " << j;
  }
}

TEST_F(JointFriction, TorquesAreFrictionAndDampingOnTheJointVelocityOfTheTwist) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> speed(-0.5, 0.5);
  const JointFrictionFeedForward options;  // scale 1, ω₀ 0.01 rad/s
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const robot::JointVector q = test::random_joints(model_, rng, 0.2);
    const robot::RobotWorkspace ws = at(q);
    // Away from singularities (smallest singular value of J ≥ 0.05) the regularisation moves
    // q̇_d by at most λ²/σ² ≈ 4e-4 of |q̇|: below 2e-4 rad/s here. σ² are the eigenvalues of
    // JᵀJ (the symmetric solver compiles in a third of an SVD's time).
    const Eigen::MatrixXd jtj = ws.J_base_tool.transpose() * ws.J_base_tool;
    const double sigma_min = std::sqrt(std::max(
        0.0, Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(jtj, Eigen::EigenvaluesOnly)
                 .eigenvalues()
                 .minCoeff()));
    if (sigma_min < 0.05) continue;
    ++checked;
    robot::JointVector qd(q.size());
    for (Eigen::Index j = 0; j < qd.size(); ++j) qd[j] = speed(rng);
    // A twist the arm can make exactly: the least squares recover its joint velocity, so the
    // torques are the model's on that velocity.
    const robot::Vector6 v_d = ws.J_base_tool * qd;
    const robot::JointVector tau = joint_friction_torques(model_, ws, v_d, options);
    ASSERT_EQ(tau.size(), q.size());
    for (Eigen::Index j = 0; j < qd.size(); ++j) {
      const robot::JointDynamics& d = model_.dynamics(static_cast<std::size_t>(j));
      const double expected = d.friction_nm * std::tanh(qd[j] / options.velocity_scale_rad_s) +
                              d.damping_nm_s_per_rad * qd[j];
      // 2e-4 rad/s moves tanh(q̇/ω₀) by at most 0.02.
      EXPECT_NEAR(tau[j], expected, 0.02 * d.friction_nm + 2e-4 * d.damping_nm_s_per_rad)
          << "trial " << trial << " joint " << j << " qd " << qd[j];
      // Where the joint clearly moves, the friction term has its sign and full size.
      if (std::abs(qd[j]) > 0.05) {
        EXPECT_GT(tau[j] * qd[j], 0.0);
        EXPECT_NEAR(std::abs(tau[j]),
                    d.friction_nm + d.damping_nm_s_per_rad * std::abs(qd[j]), 1e-4);
      }
    }
  }
  EXPECT_GE(checked, 100) << "too few well-conditioned configurations drawn";
}

TEST_F(JointFriction, ScaleMultipliesTheTorquesAndZeroTurnsThemOff) {
  robot::JointVector q(5);
  q << 0.1, 0.4, 0.7, 0.5, 0.2;
  const robot::RobotWorkspace ws = at(q);
  robot::JointVector qd(5);
  qd << 0.2, -0.1, 0.15, -0.3, 0.05;
  const robot::Vector6 v_d = ws.J_base_tool * qd;
  JointFrictionFeedForward one;
  JointFrictionFeedForward half;
  half.scale = 0.5;
  JointFrictionFeedForward off;
  off.scale = 0.0;
  const robot::JointVector t1 = joint_friction_torques(model_, ws, v_d, one);
  EXPECT_GT(t1.norm(), 0.01);
  EXPECT_LT((joint_friction_torques(model_, ws, v_d, half) - 0.5 * t1).norm(), 1e-12);
  EXPECT_EQ(joint_friction_torques(model_, ws, v_d, off).norm(), 0.0);
}

TEST_F(JointFriction, ZeroTwistGivesZeroTorques) {
  robot::JointVector q(5);
  q << 0.0, 0.3, 0.6, 0.6, 0.0;
  const robot::RobotWorkspace ws = at(q);
  const robot::JointVector tau =
      joint_friction_torques(model_, ws, robot::Vector6::Zero(), JointFrictionFeedForward{});
  ASSERT_EQ(tau.size(), 5);
  EXPECT_EQ(tau.norm(), 0.0);
}

TEST_F(JointFriction, DegenerateInputsGiveZerosNotWrongTorques) {
  robot::JointVector q(5);
  q << 0.0, 0.3, 0.6, 0.6, 0.0;
  robot::Vector6 v_d;
  v_d << 0.01, -0.02, 0.005, 0.0, 0.1, 0.0;
  // No Jacobian yet.
  robot::RobotWorkspace none(model_);
  EXPECT_EQ(joint_friction_torques(model_, none, v_d, {}).norm(), 0.0);
  const robot::RobotWorkspace ws = at(q);
  // Non-finite twist, non-finite or non-positive options.
  robot::Vector6 bad = v_d;
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(joint_friction_torques(model_, ws, bad, {}).norm(), 0.0);
  JointFrictionFeedForward o;
  o.velocity_scale_rad_s = 0.0;
  EXPECT_EQ(joint_friction_torques(model_, ws, v_d, o).norm(), 0.0);
  o = {};
  o.scale = std::numeric_limits<double>::infinity();
  EXPECT_EQ(joint_friction_torques(model_, ws, v_d, o).norm(), 0.0);
}

TEST_F(JointFriction, BoundedAndFiniteAtSingularConfigurations) {
  // Arm stretched straight up and folded: J loses rank; the regularised solve stays finite and
  // the torques stay within friction + damping × the fastest joint speed it could ask for.
  const JointFrictionFeedForward options;
  for (const auto& values : {std::array<double, 5>{0.0, 0.0, 0.0, 0.0, 0.0},
                             std::array<double, 5>{0.0, 0.0, 3.0, 0.0, 0.0},
                             std::array<double, 5>{0.5, 1.5707963, 0.0, 0.0, 0.0}}) {
    robot::JointVector q(5);
    for (Eigen::Index j = 0; j < 5; ++j) q[j] = values[static_cast<std::size_t>(j)];
    robot::RobotWorkspace ws(model_);
    if (robot::forward_kinematics(model_, q, ws) != robot::RobotStatus::kOk ||
        robot::geometric_jacobian(model_, ws) != robot::RobotStatus::kOk) {
      continue;  // outside the joint limits
    }
    robot::Vector6 v_d;
    v_d << 0.05, 0.05, 0.05, 0.2, 0.2, 0.2;
    const robot::JointVector tau = joint_friction_torques(model_, ws, v_d, options);
    ASSERT_TRUE(tau.allFinite());
    // ‖q̇_d‖ ≤ ‖Jᵀv‖ / λ² for the damped least squares.
    const double qd_max = (ws.J_base_tool.transpose() * v_d).norm() /
                          (options.regularisation * options.regularisation);
    for (Eigen::Index j = 0; j < 5; ++j) {
      const robot::JointDynamics& d = model_.dynamics(static_cast<std::size_t>(j));
      EXPECT_LE(std::abs(tau[j]), d.friction_nm + d.damping_nm_s_per_rad * qd_max + 1e-12);
    }
  }
}

}  // namespace
}  // namespace imp::control
