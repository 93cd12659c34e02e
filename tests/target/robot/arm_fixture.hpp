// Shared helpers of the robot and control tests: the arm's URDF, random joint vectors, and small
// SO(3) helpers for finite differences.
#pragma once

#include <cstdlib>
#include <random>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "target/robot/robot_model.hpp"

namespace imp::test {

/// Path of target/robot/imp_arm5.urdf: from $IMP_SOURCE_DIR (set by ctest), else the source
/// tree this test was configured from.
inline std::string arm_urdf_path() {
  if (const char* dir = std::getenv("IMP_SOURCE_DIR"); dir != nullptr && *dir != '\0') {
    return std::string(dir) + "/target/robot/imp_arm5.urdf";
  }
  return IMP_TEST_SOURCE_DIR "/target/robot/imp_arm5.urdf";
}

/// Uniform joint vector inside the position limits shrunk by `margin_rad`.
inline robot::JointVector random_joints(const robot::RobotModel& model, std::mt19937& rng,
                                        double margin_rad = 0.0) {
  robot::JointVector q(static_cast<Eigen::Index>(model.num_joints()));
  for (std::size_t i = 0; i < model.num_joints(); ++i) {
    std::uniform_real_distribution<double> u(model.limits(i).lower_rad + margin_rad,
                                             model.limits(i).upper_rad - margin_rad);
    q[static_cast<Eigen::Index>(i)] = u(rng);
  }
  return q;
}

/// Rotation vector (log map) of a rotation matrix [rad].
inline Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// exp(S(w)) for a rotation vector w [rad].
inline Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace imp::test
