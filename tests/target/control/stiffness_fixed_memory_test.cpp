// Fixed memory: the whole torque computation of a control tick (forward kinematics, Jacobian,
// gravity, the stiffness law, τ = Jᵀ(h_Δ − K_D v_e) + g) allocates nothing and takes no lock.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "target/control/stiffness_law.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/target/robot/arm_fixture.hpp"

namespace imp::control {
namespace {

TEST(StiffnessFixedMemory, TenThousandTicksAllocateNothingAndTakeNoLock) {
  // Configuration (may allocate).
  const robot::ParseResult parsed = robot::parse_urdf_file(test::arm_urdf_path());
  ASSERT_TRUE(parsed.model.has_value()) << parsed.error;
  const robot::RobotModel& model = *parsed.model;
  robot::RobotWorkspace ws(model);
  const StiffnessGains gains;
  StiffnessOutput out;
  std::mt19937 rng(31);
  std::vector<robot::JointVector> qs;
  for (int i = 0; i < 64; ++i) qs.push_back(test::random_joints(model, rng));
  robot::JointVector qdot = robot::JointVector::Constant(5, 0.2);
  Eigen::Isometry3d T_d = Eigen::Isometry3d::Identity();
  T_d.linear() = Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_d.translation() = Eigen::Vector3d(0.26, 0.025, 0.21);

  double checksum = 0.0;
  int ok = 0;
  {
    test::AllocationGuard guard;
    for (int tick = 0; tick < 10000; ++tick) {
      const robot::JointVector& q = qs[static_cast<std::size_t>(tick) % qs.size()];
      // The split path, as a controller that needs the kinematics for other things would use it…
      if (robot::forward_kinematics(model, q, ws) == robot::RobotStatus::kOk &&
          robot::geometric_jacobian(model, ws) == robot::RobotStatus::kOk &&
          robot::gravity_torques(model, ws) == robot::RobotStatus::kOk &&
          stiffness_torques(model, gains, ws, qdot, T_d, out) == LawStatus::kOk) {
        checksum += out.tau_nm.sum();
        ++ok;
      }
      // …and the one-call path.
      if (compute_stiffness_torques(model, gains, q, qdot, T_d, ws, out) == LawStatus::kOk) {
        checksum += out.tau_nm.sum();
        ++ok;
      }
      T_d.translation().z() += 1e-7;
    }
    EXPECT_EQ(guard.counts().allocations, 0u);
    EXPECT_EQ(guard.counts().frees, 0u);
    EXPECT_EQ(guard.counts().locks, 0u);
  }
  EXPECT_EQ(ok, 20000);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace imp::control
