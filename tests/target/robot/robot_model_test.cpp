// Robot model: URDF parsing and its errors, forward kinematics, the Jacobian and gravity torques
// against finite differences, limits, and the IK over the experiment's workspace.
#include "target/robot/robot_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "tests/target/robot/arm_fixture.hpp"

namespace imp::robot {
namespace {

using test::arm_urdf_path;
using test::log_so3;
using test::random_joints;

RobotModel load_arm() {
  ParseResult r = parse_urdf_file(arm_urdf_path());
  EXPECT_TRUE(r.model.has_value()) << r.error;
  return r.model.value();
}

JointVector joints(std::initializer_list<double> values) {
  JointVector q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double v : values)
    q[i++] = v;
  return q;
}

// ---- parsing ------------------------------------------------------------------------------------

TEST(RobotModel, ParsesTheArmIntoFiveJointsInChainOrder) {
  const RobotModel model = load_arm();
  ASSERT_EQ(model.num_joints(), 5u);
  EXPECT_EQ(model.num_segments(), 6u);  // five revolute joints and the fixed tool_joint
  EXPECT_EQ(model.joint_name(0), "waist");
  EXPECT_EQ(model.joint_name(1), "shoulder");
  EXPECT_EQ(model.joint_name(2), "elbow");
  EXPECT_EQ(model.joint_name(3), "wrist_pitch");
  EXPECT_EQ(model.joint_name(4), "wrist_roll");
  EXPECT_EQ(model.tip_link_name(), "tool_tip");
  EXPECT_EQ(model.joint_index("elbow"), 2u);
  EXPECT_FALSE(model.joint_index("tool_joint").has_value());  // fixed joints are not actuated
  EXPECT_EQ(model.link_segment("tool_tip"), 5u);
}

TEST(RobotModel, ReadsLimitsDynamicsAndMasses) {
  const RobotModel model = load_arm();
  const JointLimits& elbow = model.limits(2);
  EXPECT_DOUBLE_EQ(elbow.lower_rad, -2.2);
  EXPECT_DOUBLE_EQ(elbow.upper_rad, 1.9);
  EXPECT_DOUBLE_EQ(elbow.effort_nm, 6.0);
  EXPECT_DOUBLE_EQ(elbow.velocity_rad_s, 6.6);
  EXPECT_DOUBLE_EQ(model.dynamics(4).damping_nm_s_per_rad, 0.03);
  EXPECT_DOUBLE_EQ(model.dynamics(4).friction_nm, 0.01);
  EXPECT_DOUBLE_EQ(model.effort_limits_nm()[3], 2.5);
  EXPECT_DOUBLE_EQ(model.velocity_limits_rad_s()[0], 6.6);
  EXPECT_DOUBLE_EQ(model.lower_limits_rad()[1], model.limits(1).lower_rad);
  EXPECT_DOUBLE_EQ(model.upper_limits_rad()[4], model.limits(4).upper_rad);
  // Every link after the base: 0.20 + 0.25 + 0.18 + 0.12 + 0.08 + 0.001 kg.
  EXPECT_NEAR(model.moving_mass_kg(), 0.831, 1e-12);
  EXPECT_EQ(model.gravity_base_m_s2(), Eigen::Vector3d(0.0, 0.0, -9.81));
}

/// A two-joint arm with a fixed side link, as URDF text with placeholders replaced by tests.
std::string small_urdf(
    const std::string& joint1_type = "revolute",
    const std::string& joint1_extra = R"(<limit lower="-1" upper="1" effort="2" velocity="3"/>)",
    const std::string& extra = "") {
  return R"(<?xml version="1.0"?>
<robot name="small">
  <link name="base_link"/>
  <link name="a"/>
  <link name="b"><inertial><origin xyz="0.5 0 0"/><mass value="0"/>
    <inertia ixx="0" iyy="0" izz="0"/></inertial></link>
  <link name="side"><inertial><origin xyz="0.1 0 0" rpy="0 0 0.3"/><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.03"/></inertial></link>
  <link name="tip"/>
  <joint name="j1" type=")" +
         joint1_type + R"(">
    <parent link="base_link"/><child link="a"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    )" + joint1_extra +
         R"(
  </joint>
  <joint name="j2" type="revolute">
    <parent link="a"/><child link="b"/><axis xyz="0 2 0"/>
    <limit lower="-2" upper="2" effort="2" velocity="3"/>
  </joint>
  <joint name="side_joint" type="fixed">
    <parent link="b"/><child link="side"/><origin xyz="0.4 0 0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="b"/><child link="tip"/><origin xyz="1 0 0"/>
  </joint>
)" + extra +
         "</robot>\n";
}

TEST(RobotModel, LumpsFixedSideLinksIntoTheirChainLink) {
  const ParseResult r = parse_urdf_string(small_urdf(), "small.urdf", {"base_link", "tip"});
  ASSERT_TRUE(r.model.has_value()) << r.error;
  const RobotModel& model = *r.model;
  ASSERT_EQ(model.num_joints(), 2u);
  const Inertial& b = model.segment(1).inertial;
  EXPECT_DOUBLE_EQ(b.mass_kg, 1.0);
  EXPECT_NEAR((b.com_link_m - Eigen::Vector3d(0.5, 0, 0)).norm(), 0.0, 1e-15);
  // The side link's mass 1 kg sits 0.5 m from joint j2 (axis y): τ = m g 0.5 cos q2.
  RobotWorkspace ws(model);
  for (const double q2 : {0.0, 0.4, -1.1}) {
    ASSERT_EQ(forward_kinematics(model, joints({0.3, q2}), ws), RobotStatus::kOk);
    ASSERT_EQ(gravity_torques(model, ws), RobotStatus::kOk);
    EXPECT_NEAR(ws.tau_gravity_nm[1], -1.0 * 9.81 * 0.5 * std::cos(q2), 1e-12) << q2;
    EXPECT_NEAR(ws.tau_gravity_nm[0], 0.0, 1e-12);  // vertical waist axis carries no gravity
  }
  EXPECT_NEAR(model.segment(1).axis_joint.norm(), 1.0, 1e-15);  // axis "0 2 0" normalised
}

struct BadUrdf {
  std::string what;
  std::string urdf;
  std::string expected;  // must appear in the error
};

TEST(RobotModel, RejectsMalformedUrdfWithMessagesNamingFileAndElement) {
  const std::string limit = R"(<limit lower="-1" upper="1" effort="2" velocity="3"/>)";
  std::string nine_joints = "<robot name=\"r\"><link name=\"base_link\"/>";
  for (int i = 1; i <= 9; ++i) {
    nine_joints += "<link name=\"l" + std::to_string(i) + "\"/><joint name=\"j" +
                   std::to_string(i) + "\" type=\"revolute\"><parent link=\"" +
                   (i == 1 ? std::string("base_link") : "l" + std::to_string(i - 1)) +
                   "\"/><child link=\"l" + std::to_string(i) + "\"/>" + limit + "</joint>";
  }
  nine_joints += "</robot>";
  auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  const std::string bad_number =
      replaced(small_urdf(), R"(<origin xyz="0 0 0.1"/>)", R"(<origin xyz="0 0 abc"/>)");
  const BadUrdf cases[] = {
      {"prismatic", small_urdf("prismatic"),
       "t.urdf:10: <joint name=\"j1\">: joint type 'prismatic' is not supported"},
      {"continuous", small_urdf("continuous"), "joint type 'continuous' is not supported"},
      {"no limit", small_urdf("revolute", ""),
       "<joint name=\"j1\">: a revolute joint needs <limit>"},
      {"bad number", bad_number,
       "t.urdf:11: <origin>: attribute 'xyz' is \"0 0 abc\", expected 3 finite numbers"},
      {"inverted limits",
       small_urdf("revolute", R"(<limit lower="1" upper="-1" effort="2" velocity="3"/>)"),
       "<limit>: lower 1.000000 must be below upper -1.000000"},
      {"missing effort", small_urdf("revolute", R"(<limit lower="-1" upper="1" velocity="3"/>)"),
       "<limit>: missing attribute 'effort'"},
      {"zero axis", replaced(small_urdf(), R"(<axis xyz="0 0 1"/>)", R"(<axis xyz="0 0 0"/>)"),
       "<axis>: axis xyz is the zero vector"},
      {"mimic", small_urdf("revolute", limit + R"(<mimic joint="j2"/>)"), "<mimic>"},
      {"unknown child",
       small_urdf(
           "revolute", limit,
           R"(<joint name="x" type="fixed"><parent link="b"/><child link="ghost"/></joint>)"),
       "<joint name=\"x\">: child link 'ghost' is not defined"},
      {"moving branch",
       small_urdf(
           "revolute", limit,
           R"(<link name="c"/><joint name="branch" type="revolute"><parent link="a"/>)"
           R"(<child link="c"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>)"),
       "revolute joint 'branch' is not on the chain base_link -> tip"},
      {"duplicate link", small_urdf("revolute", limit, R"(<link name="a"/>)"),
       "<link name=\"a\">: duplicate link name"},
      {"negative mass",
       R"(<robot name="r"><link name="base_link"/><link name="tip"><inertial><mass value="-1"/>)"
       R"(<inertia ixx="1" iyy="1" izz="1"/></inertial></link></robot>)",
       "<mass>: mass -1.000000 kg is negative"},
      {"nine joints", nine_joints, "more than 8 revolute joints"},
      {"no robot", "<robot_not/>", "no <robot> root element"},
      {"not xml", "<robot><link name=\"a\"></robot>", "t.urdf: not well-formed XML"},
  };
  for (const BadUrdf& c : cases) {
    ParseOptions options;
    options.tip_link = c.what == "nine joints" ? "l9" : "tip";
    const ParseResult r = parse_urdf_string(c.urdf, "t.urdf", options);
    EXPECT_FALSE(r.model.has_value()) << c.what;
    EXPECT_EQ(r.error.rfind("t.urdf", 0), 0u) << c.what << ": " << r.error;
    EXPECT_NE(r.error.find(c.expected), std::string::npos) << c.what << ": " << r.error;
  }
}

TEST(RobotModel, RejectsTipsThatAreNotBelowTheBase) {
  const std::string urdf = small_urdf();
  ParseOptions options;
  options.tip_link = "nope";
  EXPECT_NE(parse_urdf_string(urdf, "t.urdf", options).error.find("tip link 'nope' is not defined"),
            std::string::npos);
  options.base_link = "b";
  options.tip_link = "a";
  EXPECT_NE(parse_urdf_string(urdf, "t.urdf", options)
                .error.find("tip link 'a' is not a descendant of base link 'b'"),
            std::string::npos);
  options.base_link = "a";
  options.tip_link = "a";
  EXPECT_FALSE(parse_urdf_string(urdf, "t.urdf", options).model.has_value());
  const ParseResult missing = parse_urdf_file("/nonexistent/arm.urdf");
  EXPECT_NE(missing.error.find("/nonexistent/arm.urdf: cannot read the URDF"), std::string::npos)
      << missing.error;
}

TEST(RobotModel, DetectsJointLoops) {
  const std::string urdf = R"(<robot name="r"><link name="base_link"/><link name="x"/>
    <link name="y"/><link name="tip"/>
    <joint name="a" type="fixed"><parent link="x"/><child link="y"/></joint>
    <joint name="b" type="fixed"><parent link="y"/><child link="x"/></joint>
    <joint name="c" type="fixed"><parent link="base_link"/><child link="tip"/></joint></robot>)";
  const ParseResult r = parse_urdf_string(urdf, "loop.urdf");
  EXPECT_FALSE(r.model.has_value());
  EXPECT_NE(r.error.find("loop.urdf: the joints form a loop"), std::string::npos) << r.error;
}

// ---- kinematics ---------------------------------------------------------------------------------

TEST(ForwardKinematics, ToolTipAtZeroIsWhereTheUrdfHeaderSays) {
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  ASSERT_EQ(forward_kinematics(model, JointVector::Zero(5), ws), RobotStatus::kOk);
  // Shoulder at z = 0.072 + 0.04; elbow +0.03 x, +0.20 z; wrist +0.20 x; roll +0.05 x; tip +0.04
  // x, −0.06 z. The tool points down (z = −z_base) with x forward.
  EXPECT_NEAR((ws.T_base_tool.translation() - Eigen::Vector3d(0.32, 0.0, 0.252)).norm(), 0.0,
              1e-15);
  EXPECT_NEAR((ws.T_base_tool.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ws.T_base_tool.linear().col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-15);
  // A waist turn of 90° swings the tip to +y.
  ASSERT_EQ(forward_kinematics(model, joints({std::numbers::pi / 2, 0, 0, 0, 0}), ws),
            RobotStatus::kOk);
  EXPECT_NEAR((ws.T_base_tool.translation() - Eigen::Vector3d(0.0, 0.32, 0.252)).norm(), 0.0,
              1e-15);
}

TEST(ForwardKinematics, RejectsWrongSizesAndNonFiniteJoints) {
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  EXPECT_EQ(forward_kinematics(model, JointVector::Zero(4), ws), RobotStatus::kWrongSize);
  EXPECT_EQ(geometric_jacobian(model, ws), RobotStatus::kNotComputed);
  EXPECT_EQ(gravity_torques(model, ws), RobotStatus::kNotComputed);
  JointVector q = JointVector::Zero(5);
  q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(forward_kinematics(model, q, ws), RobotStatus::kNonFinite);
  EXPECT_FALSE(ws.kinematics_valid);
  EXPECT_TRUE(std::isnan(gravity_potential_j(model, ws)));
}

TEST(GeometricJacobian, MatchesCentralFiniteDifferencesOfForwardKinematics) {
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  RobotWorkspace ws_fd(model);
  std::mt19937 rng(7);
  constexpr double kH = 1e-6;
  double worst_linear = 0.0;
  double worst_angular = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = random_joints(model, rng);
    ASSERT_EQ(forward_kinematics(model, q, ws), RobotStatus::kOk);
    ASSERT_EQ(geometric_jacobian(model, ws), RobotStatus::kOk);
    ASSERT_EQ(ws.J_base_tool.cols(), 5);
    for (Eigen::Index j = 0; j < 5; ++j) {
      JointVector qp = q;
      JointVector qm = q;
      qp[j] += kH;
      qm[j] -= kH;
      ASSERT_EQ(forward_kinematics(model, qp, ws_fd), RobotStatus::kOk);
      const Eigen::Isometry3d Tp = ws_fd.T_base_tool;
      ASSERT_EQ(forward_kinematics(model, qm, ws_fd), RobotStatus::kOk);
      const Eigen::Isometry3d Tm = ws_fd.T_base_tool;
      const Eigen::Vector3d v_fd = (Tp.translation() - Tm.translation()) / (2 * kH);
      // ω: the base-frame rotation vector taking R(q − h) to R(q + h), over 2h.
      const Eigen::Vector3d w_fd = log_so3(Tp.linear() * Tm.linear().transpose()) / (2 * kH);
      worst_linear = std::max(worst_linear, (ws.J_base_tool.col(j).head<3>() - v_fd).norm());
      worst_angular = std::max(worst_angular, (ws.J_base_tool.col(j).tail<3>() - w_fd).norm());
    }
  }
  EXPECT_LT(worst_linear, 1e-8);
  EXPECT_LT(worst_angular, 1e-8);
}

TEST(GravityTorques, AreTheGradientOfTheGravitationalPotential) {
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  RobotWorkspace ws_fd(model);
  std::mt19937 rng(11);
  constexpr double kH = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = random_joints(model, rng);
    ASSERT_EQ(forward_kinematics(model, q, ws), RobotStatus::kOk);
    ASSERT_EQ(gravity_torques(model, ws), RobotStatus::kOk);
    for (Eigen::Index j = 0; j < 5; ++j) {
      JointVector qp = q;
      JointVector qm = q;
      qp[j] += kH;
      qm[j] -= kH;
      ASSERT_EQ(forward_kinematics(model, qp, ws_fd), RobotStatus::kOk);
      const double up = gravity_potential_j(model, ws_fd);
      ASSERT_EQ(forward_kinematics(model, qm, ws_fd), RobotStatus::kOk);
      const double um = gravity_potential_j(model, ws_fd);
      worst = std::max(worst, std::abs(ws.tau_gravity_nm[j] - (up - um) / (2 * kH)));
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(GravityTorques, AtZeroLoadTheShoulderWithTheForearmAndToolOutFront) {
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  ASSERT_EQ(forward_kinematics(model, JointVector::Zero(5), ws), RobotStatus::kOk);
  ASSERT_EQ(gravity_torques(model, ws), RobotStatus::kOk);
  // Shoulder (axis +y at x = 0): every link's mass times its com x, times −g.
  // upper arm 0.25·0.012, forearm 0.18·0.13, wrist 0.12·0.255, tool 0.08·0.31, tip 0.001·0.32.
  const double moment = 0.25 * 0.012 + 0.18 * 0.13 + 0.12 * 0.255 + 0.08 * 0.31 + 0.001 * 0.32;
  EXPECT_NEAR(ws.tau_gravity_nm[1], -9.81 * moment, 1e-12);
  EXPECT_NEAR(ws.tau_gravity_nm[0], 0.0, 1e-15);
  EXPECT_NEAR(ws.tau_gravity_nm[4], 0.0, 1e-15);  // roll axis along x, tool com below it
  // Reversing gravity reverses every torque.
  RobotModel flipped = model;
  flipped.set_gravity_base_m_s2(Eigen::Vector3d(0, 0, 9.81));
  RobotWorkspace ws2(flipped);
  ASSERT_EQ(forward_kinematics(flipped, JointVector::Zero(5), ws2), RobotStatus::kOk);
  ASSERT_EQ(gravity_torques(flipped, ws2), RobotStatus::kOk);
  EXPECT_NEAR(ws2.tau_gravity_nm[1], 9.81 * moment, 1e-12);
}

TEST(JointLimits, WithinAndClampRespectTheUrdfLimits) {
  const RobotModel model = load_arm();
  JointVector q = joints({0.0, 0.0, 1.95, 0.0, -3.0});  // elbow above 1.9, roll below −2.6
  EXPECT_FALSE(within_position_limits(model, q));
  clamp_to_position_limits(model, q);
  EXPECT_DOUBLE_EQ(q[2], 1.9);
  EXPECT_DOUBLE_EQ(q[4], -2.6);
  EXPECT_TRUE(within_position_limits(model, q));
  EXPECT_FALSE(within_position_limits(model, q, 0.01));  // on the limit, not inside a margin
  EXPECT_FALSE(within_position_limits(model, JointVector::Zero(4)));
  q[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(within_position_limits(model, q));
}

// ---- inverse kinematics -------------------------------------------------------------------------

TEST(ToolIk, ReachesEveryTargetOfTheHemisphereExperimentWithinLimits) {
  // DESIGN.md section 8: balloon centre (0.26, 0.025, 0.08) m, radius 0.10 or 0.11 m, tool tip at
  // offset +3 cm or 0 cm, polar angle 0…0.5 rad, all azimuths, tool z along the inward normal.
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  const Eigen::Vector3d centre(0.26, 0.025, 0.08);
  int solved = 0;
  int total = 0;
  double worst_residual = 0.0;
  double min_margin = 1e9;
  for (const double radius : {0.10, 0.11}) {
    for (const double offset : {0.0, 0.03}) {
      for (int i_theta = 0; i_theta < 6; ++i_theta) {
        const double theta = 0.5 * i_theta / 5.0;
        for (int i_phi = 0; i_phi < 24; ++i_phi) {
          const double phi = 2.0 * std::numbers::pi * i_phi / 24.0;
          const Eigen::Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                  std::cos(theta));
          const Eigen::Vector3d p = centre + (radius + offset) * n;
          // Seed: face the target, upper arm and forearm in a mid posture.
          JointVector seed = joints({std::atan2(p.y(), p.x()), 0.3, -0.3, 1.4, 0.0});
          const IkResult r = solve_tool_ik(model, p, -n, seed, ws);
          ++total;
          if (r.converged && r.within_limits && r.residual < 1e-6) ++solved;
          worst_residual = std::max(worst_residual, r.residual);
          for (std::size_t j = 0; j < 5; ++j) {
            const double qj = r.q_rad[static_cast<Eigen::Index>(j)];
            min_margin = std::min(
                {min_margin, qj - model.limits(j).lower_rad, model.limits(j).upper_rad - qj});
          }
          EXPECT_TRUE(r.converged) << "R " << radius << " d " << offset << " theta " << theta
                                   << " phi " << phi << " residual " << r.residual;
        }
      }
    }
  }
  EXPECT_EQ(solved, total);
  EXPECT_LT(worst_residual, 1e-6);
  EXPECT_GT(min_margin, 0.0);
  std::printf("IK: %d/%d targets, worst residual %.3g, smallest limit margin %.3f rad\n", solved,
              total, worst_residual, min_margin);
}

TEST(ToolIk, ReportsFailureForAnUnreachableTarget) {
  const RobotModel model = load_arm();
  RobotWorkspace ws(model);
  const IkResult r = solve_tool_ik(model, Eigen::Vector3d(1.0, 0.0, 0.2), Eigen::Vector3d(0, 0, -1),
                                   JointVector::Zero(5), ws);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error_m, 0.4);  // the arm reaches about 0.5 m from the shoulder
  EXPECT_TRUE(r.within_limits);
  const IkResult bad = solve_tool_ik(model, Eigen::Vector3d(0.3, 0.0, 0.2), Eigen::Vector3d::Zero(),
                                     JointVector::Zero(5), ws);
  EXPECT_FALSE(bad.converged);
}

}  // namespace
}  // namespace imp::robot
