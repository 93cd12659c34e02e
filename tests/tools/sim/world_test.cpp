// The MuJoCo world: a gravity-compensated arm (τ = g(q) from the target's robot model) stays
// still, torques saturate at the limits, a scripted press gives the configured contact force
// (kinematically and as a dynamic equilibrium), and the arm occludes the balloon in the camera.
#include "tools/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "target/robot/robot_model.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::sim {
namespace {

Scenario still_scenario(double radius_m = 0.10) {
  Scenario sc;
  sc.object.motion = ObjectMotion::kStill;
  sc.object.still_radius_m = radius_m;
  return sc;
}

GravityCompensation gravity_of(const Scenario& sc) {
  const auto& g = sc.physics.gravity_m_s2;
  return GravityCompensation(resolved_urdf_path(sc.robot), Eigen::Vector3d(g[0], g[1], g[2]));
}

TEST(World, GravityCompensatedArmStaysStillForTenSeconds) {
  const Scenario sc;  // the paper's pose: tool tip 3 cm above the pole
  SimulationOptions options;
  options.render = false;
  Simulation sim(sc, options);
  GravityCompensation g = gravity_of(sc);
  std::vector<double> gq(sim.world().joint_count());
  sim.set_torque_source([&](const World& w, std::span<double> tau) {
    g.torques(w.joint_positions(), gq);
    for (std::size_t j = 0; j < tau.size(); ++j) tau[j] += gq[j];
  });
  const std::vector<double> q0(sim.world().joint_positions().begin(),
                               sim.world().joint_positions().end());
  double worst = 0.0;
  while (sim.now_ns() < 10'000'000'000) {
    ASSERT_TRUE(sim.step());
    for (std::size_t j = 0; j < q0.size(); ++j) {
      worst = std::max(worst, std::abs(sim.world().joint_positions()[j] - q0[j]));
    }
  }
  EXPECT_EQ(sim.now_ns(), 10'000'000'000);
  EXPECT_LT(worst, 1e-4) << "max joint drift [rad]";
  // The tool did not touch the balloon (it starts 3 cm above it).
  EXPECT_FALSE(sim.world().contact_now().in_contact);
}

TEST(World, WithoutCompensationTheArmFalls) {
  // The reference for the test above: gravity does act on the arm.
  const Scenario sc;
  SimulationOptions options;
  options.render = false;
  Simulation sim(sc, options);
  const double q1 = sim.world().joint_positions()[1];
  sim.run_until_ns(500'000'000);
  // With the servos' reflected rotor inertia (physics.joint_armature_kg_m2) and the URDF's
  // damping the arm sags slowly (about 8 mrad in 0.5 s), still 20× more than the 1e-4 rad that
  // the compensated hold above allows.
  EXPECT_GT(std::abs(sim.world().joint_positions()[1] - q1), 2e-3);
}

TEST(World, TorquesSaturateAtTheLimits) {
  const Scenario sc;
  World w(sc);
  ASSERT_EQ(w.joint_count(), 5u);
  const std::vector<double> big{100.0, -100.0, 7.0, 3.0, -2.6};
  w.set_joint_torques(big);
  const std::vector<double> expected{6.0, -6.0, 6.0, 2.5, -2.5};  // the URDF's effort limits
  for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(w.joint_torques()[j], expected[j]) << j;
  const std::vector<double> small{1.0, -0.5, 0.25, 0.0, 2.4};
  w.set_joint_torques(small);
  for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(w.joint_torques()[j], small[j]);
  EXPECT_THROW(w.set_joint_torques(std::vector<double>{1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(w.set_joint_torques(std::vector<double>{0.0, NAN, 0.0, 0.0, 0.0}),
               std::invalid_argument);
  // The scenario's limits replace the URDF's.
  Scenario limited = sc;
  limited.robot.torque_limits_nm = {1.0, 1.0, 1.0, 0.5, 0.5};
  World wl(limited);
  wl.set_joint_torques(big);
  EXPECT_EQ(wl.joint_torques()[0], 1.0);
  EXPECT_EQ(wl.joint_torques()[4], -0.5);
  // The applied torque is what the step logs.
  wl.step();
  EXPECT_EQ(wl.last_step().tau_nm[1], -1.0);
}

TEST(World, BadUrdfIsNamed) {
  Scenario sc;
  sc.robot.urdf = "/nonexistent/arm.urdf";
  try {
    World w(sc);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.urdf"), std::string::npos) << e.what();
  }
}

TEST(World, ScriptedPressGivesTheConfiguredForce) {
  for (const double R : {0.10, 0.11}) {
    const Scenario sc = still_scenario(R);
    World w(sc);
    const robot::ParseResult parsed = robot::parse_urdf_file(resolved_urdf_path(sc.robot));
    ASSERT_TRUE(parsed.model) << parsed.error;
    robot::RobotWorkspace ws(*parsed.model);
    const Eigen::Vector3d c = w.balloon().center_base_m();
    const double k = w.balloon().stiffness_n_per_m(R);
    robot::JointVector seed(5);
    for (std::size_t j = 0; j < 5; ++j) seed[static_cast<Eigen::Index>(j)] = w.joint_positions()[j];
    // Above the surface: no force; then pressed in by δ along the pole, pointing down.
    for (const double delta : {-0.005, -0.0001, 0.001, 0.004, 0.008, 0.015}) {
      const robot::IkResult ik = robot::solve_tool_ik(
          *parsed.model, c + Eigen::Vector3d(0.0, 0.0, R - delta), -Eigen::Vector3d::UnitZ(), seed, ws);
      ASSERT_TRUE(ik.converged) << delta;
      std::vector<double> q(5), zero(5, 0.0);
      for (std::size_t j = 0; j < 5; ++j) q[j] = ik.q_rad[static_cast<Eigen::Index>(j)];
      w.set_joint_state(q, zero);
      EXPECT_NEAR((w.tool_pose().translation() - (c + Eigen::Vector3d(0, 0, R - delta))).norm(), 0.0, 1e-7);
      const ContactState cs = w.contact_now();
      if (delta <= 0.0) {
        EXPECT_FALSE(cs.in_contact) << delta;
        EXPECT_EQ(cs.force_n, 0.0);
      } else {
        ASSERT_TRUE(cs.in_contact) << delta;
        EXPECT_NEAR(cs.penetration_m, delta, 1e-7);
        EXPECT_NEAR(cs.force_n, k * delta, k * 1e-7) << "R " << R << " δ " << delta;
        EXPECT_GT(cs.force_base_n.z(), 0.999 * cs.force_n);  // pushes the tool up
      }
      seed = ik.q_rad;
    }
  }
  // Stiffer at the larger radius for the same depth.
  EXPECT_GT(World(still_scenario(0.11)).balloon().stiffness_n_per_m(0.11),
            World(still_scenario(0.10)).balloon().stiffness_n_per_m(0.10));
}

TEST(World, PushingDownSettlesWhereTheContactForceBalancesThePush) {
  const Scenario sc = still_scenario(0.10);
  SimulationOptions options;
  options.render = false;
  Simulation sim(sc, options);
  GravityCompensation g = gravity_of(sc);
  const robot::ParseResult parsed = robot::parse_urdf_file(resolved_urdf_path(sc.robot));
  ASSERT_TRUE(parsed.model);
  robot::RobotWorkspace ws(*parsed.model);
  // A 2 N push down on the tool tip, the tip held over the pole by a lateral spring (the dome
  // is frictionless: a bare push would slide off it), the wrist held by a joint spring so the
  // tool keeps pointing down, all damped.
  const double push_n = 2.0;
  const Eigen::Vector3d pole = sim.world().balloon().center_base_m() + Eigen::Vector3d(0, 0, 0.10);
  const std::vector<double> q0(sim.world().joint_positions().begin(),
                               sim.world().joint_positions().end());
  std::vector<double> gq(5);
  sim.set_torque_source([&](const World& w, std::span<double> tau) {
    robot::JointVector q(5);
    for (std::size_t j = 0; j < 5; ++j) q[static_cast<Eigen::Index>(j)] = w.joint_positions()[j];
    ASSERT_EQ(robot::forward_kinematics(*parsed.model, q, ws), robot::RobotStatus::kOk);
    ASSERT_EQ(robot::geometric_jacobian(*parsed.model, ws), robot::RobotStatus::kOk);
    g.torques(w.joint_positions(), gq);
    const Eigen::Vector3d p = w.tool_pose().translation();
    const Eigen::Vector3d v = w.tool_velocity();
    Eigen::Vector3d f(300.0 * (pole.x() - p.x()) - 20.0 * v.x(),
                      300.0 * (pole.y() - p.y()) - 20.0 * v.y(), -push_n - 20.0 * v.z());
    const Eigen::VectorXd jt = ws.J_base_tool.topRows<3>().transpose() * f;
    for (std::size_t j = 0; j < 5; ++j) {
      tau[j] += gq[j] + jt[static_cast<Eigen::Index>(j)] - 0.05 * w.joint_velocities()[j];
    }
    for (std::size_t j = 3; j < 5; ++j) tau[j] += 1.0 * (q0[j] - w.joint_positions()[j]);
  });
  sim.run_until_ns(3'000'000'000);
  // Average over the last half second.
  double fz = 0.0, delta = 0.0;
  for (int i = 0; i < 500; ++i) {
    sim.step();
    fz += sim.world().last_step().contact.force_base_n.z() / 500.0;
    delta += sim.world().last_step().contact.penetration_m / 500.0;
  }
  EXPECT_TRUE(sim.world().contact_now().in_contact);
  EXPECT_NEAR(fz, push_n, 0.1 * push_n) << "contact force balancing the push";
  EXPECT_NEAR(delta, fz / 250.0, 1e-4) << "δ = F / k(R_min) at rest";
  EXPECT_LT(sim.world().tool_velocity().norm(), 1e-3) << "settled";
}

TEST(World, ArmOccludesTheBalloonInTheCamera) {
  Scenario sc;
  sc.camera.noise.enabled = false;
  World w(sc);
  Renderer r(sc.camera, sc.object, sc.scene);
  SceneState scene;
  w.scene_state(scene);
  ASSERT_FALSE(scene.robot.cylinders.empty() && scene.robot.boxes.empty());
  host::RgbdFrame frame;
  FrameGroundTruth with_arm, without_arm;
  r.render(scene, 0, frame, with_arm);
  SceneState bare = scene;
  bare.robot = RobotShapes{};
  r.render(bare, 0, frame, without_arm);
  std::size_t hidden = 0;
  for (std::size_t i = 0; i < with_arm.label.size(); ++i) {
    hidden += without_arm.is_object(i) &&
              with_arm.label[i] == static_cast<std::uint8_t>(PixelLabel::kRobot);
  }
  EXPECT_GT(with_arm.robot_pixels, 1000u);
  EXPECT_GT(hidden, 100u) << "the arm hides part of the balloon (paper Fig. 1c)";
  EXPECT_EQ(without_arm.object_pixels - with_arm.object_pixels, hidden);
  EXPECT_LT(with_arm.patch_visible_fraction, without_arm.patch_visible_fraction);
}

}  // namespace
}  // namespace imp::sim
