// The robot model against MuJoCo 2.2.2 loading the same URDF (the single source of truth of the
// arm): link poses, the tool-tip Jacobian and the gravity torques at 1000 random configurations.
// MuJoCo is used only here, never in target/.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <random>
#include <string>

#include "target/robot/robot_model.hpp"
#include "tests/target/robot/arm_fixture.hpp"

namespace imp::robot {
namespace {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

TEST(RobotModelVsMujoco, LinkPosesJacobianAndGravityAgreeAtRandomConfigurations) {
  const std::string path = test::arm_urdf_path();
  const ParseResult parsed = parse_urdf_file(path);
  ASSERT_TRUE(parsed.model.has_value()) << parsed.error;
  const RobotModel& model = *parsed.model;

  std::array<char, 1000> error{};
  std::unique_ptr<mjModel, MjModelDeleter> m(
      mj_loadXML(path.c_str(), nullptr, error.data(), static_cast<int>(error.size())));
  ASSERT_TRUE(m != nullptr) << error.data();
  std::unique_ptr<mjData, MjDataDeleter> d(mj_makeData(m.get()));
  ASSERT_EQ(m->nv, 5);
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], model.gravity_base_m_s2().z());

  // MuJoCo's bodies carry the URDF link names (fusestatic="false" keeps tool_tip), its joints the
  // URDF joint names.
  std::array<int, kMaxSegments> body_of_segment{};
  for (std::size_t s = 0; s < model.num_segments(); ++s) {
    const std::string link(model.segment(s).link_name.view());
    body_of_segment[s] = mj_name2id(m.get(), mjOBJ_BODY, link.c_str());
    ASSERT_GE(body_of_segment[s], 0) << link;
  }
  std::array<int, kMaxJoints> qpos_of_joint{};
  std::array<int, kMaxJoints> dof_of_joint{};
  for (std::size_t j = 0; j < model.num_joints(); ++j) {
    const std::string name(model.joint_name(j));
    const int id = mj_name2id(m.get(), mjOBJ_JOINT, name.c_str());
    ASSERT_GE(id, 0) << name;
    qpos_of_joint[j] = m->jnt_qposadr[id];
    dof_of_joint[j] = m->jnt_dofadr[id];
  }
  const int tip_body = body_of_segment[model.num_segments() - 1];

  RobotWorkspace ws(model);
  std::mt19937 rng(2022);
  std::array<mjtNum, 3 * 5> jacp{};
  std::array<mjtNum, 3 * 5> jacr{};
  double worst_pose = 0.0;
  double worst_jacobian = 0.0;
  double worst_gravity = 0.0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = test::random_joints(model, rng);
    for (std::size_t j = 0; j < model.num_joints(); ++j) {
      d->qpos[qpos_of_joint[j]] = q[static_cast<Eigen::Index>(j)];
    }
    for (int v = 0; v < m->nv; ++v)
      d->qvel[v] = 0.0;
    mj_forward(m.get(), d.get());

    ASSERT_EQ(forward_kinematics(model, q, ws), RobotStatus::kOk);
    ASSERT_EQ(geometric_jacobian(model, ws), RobotStatus::kOk);
    ASSERT_EQ(gravity_torques(model, ws), RobotStatus::kOk);

    for (std::size_t s = 0; s < model.num_segments(); ++s) {
      const int b = body_of_segment[s];
      const Eigen::Map<const Eigen::Vector3d> xpos(d->xpos + 3 * b);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> xmat(d->xmat + 9 * b);
      worst_pose = std::max(worst_pose, (ws.T_base_link[s].translation() - xpos).norm());
      worst_pose = std::max(worst_pose, (ws.T_base_link[s].linear() - xmat).cwiseAbs().maxCoeff());
    }
    worst_pose = std::max(worst_pose, (ws.T_base_tool.translation() -
                                       Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * tip_body))
                                          .norm());

    // Jacobian of the tool_tip body origin.
    mj_jac(m.get(), d.get(), jacp.data(), jacr.data(), d->xpos + 3 * tip_body, tip_body);
    for (std::size_t j = 0; j < model.num_joints(); ++j) {
      const auto c = static_cast<Eigen::Index>(j);
      for (int r = 0; r < 3; ++r) {
        worst_jacobian = std::max(
            worst_jacobian, std::abs(ws.J_base_tool(r, c) -
                                     jacp[static_cast<std::size_t>(5 * r + dof_of_joint[j])]));
        worst_jacobian = std::max(
            worst_jacobian, std::abs(ws.J_base_tool(3 + r, c) -
                                     jacr[static_cast<std::size_t>(5 * r + dof_of_joint[j])]));
      }
      // With q̇ = 0, qfrc_bias is the gravity term alone (damping, armature and frictionloss do
      // not enter it).
      worst_gravity =
          std::max(worst_gravity, std::abs(ws.tau_gravity_nm[c] - d->qfrc_bias[dof_of_joint[j]]));
    }
  }
  EXPECT_LT(worst_pose, 1e-9);
  EXPECT_LT(worst_jacobian, 1e-9);
  EXPECT_LT(worst_gravity, 1e-9);
  std::printf("vs MuJoCo, 1000 configurations: pose %.2e, Jacobian %.2e, gravity %.2e N*m\n",
              worst_pose, worst_jacobian, worst_gravity);
}

}  // namespace
}  // namespace imp::robot
