// Per-call cost of the control tick's robot and law computations on the imp_arm5 model, each
// beside a baseline measured in the same run (`imp bench` prints ratio = benchmark / baseline):
//   BM_ForwardKinematics       ← _Baseline: the textbook chain of dynamic-size 4×4 homogeneous
//                                matrix products (Eigen::MatrixXd) for the same joints;
//   BM_GeometricJacobian       ← _Baseline: the Jacobian by forward differences of forward
//                                kinematics (n + 1 FK passes);
//   BM_GravityTorques          ← _Baseline: the gradient of the gravitational potential by
//                                forward differences (n + 1 FK passes and potentials);
//   BM_ElasticWrench           ← _Baseline: a plain diagonal spring on the position error and
//                                the axis-angle rotation error (no coupling moment, no energies);
//   BM_WholeTorqueComputation  ← _Baseline: the robot queries the law needs (FK + Jacobian +
//                                gravity) without the law itself.
//   target_control_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "target/control/stiffness_law.hpp"
#include "tests/target/robot/arm_fixture.hpp"

namespace imp::control {
namespace {

struct Setup {
  Setup() {
    robot::ParseResult parsed = robot::parse_urdf_file(test::arm_urdf_path());
    if (!parsed.model) {
      std::fprintf(stderr, "target_control_bench: %s\n", parsed.error.c_str());
      std::exit(1);
    }
    model = *parsed.model;
    std::mt19937 rng(1);
    for (int i = 0; i < 256; ++i) qs.push_back(test::random_joints(model, rng));
    qdot = robot::JointVector::Constant(5, 0.3);
    T_d.linear() = Eigen::AngleAxisd(2.8, Eigen::Vector3d(1, 0.2, 0).normalized()).toRotationMatrix();
    T_d.translation() = Eigen::Vector3d(0.26, 0.025, 0.21);
  }
  robot::RobotModel model;
  std::vector<robot::JointVector> qs;
  robot::JointVector qdot;
  Eigen::Isometry3d T_d = Eigen::Isometry3d::Identity();
  StiffnessGains gains;
};

Setup& setup() {
  static Setup s;
  return s;
}

void BM_ForwardKinematics(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot::forward_kinematics(s.model, s.qs[i++ & 255], ws));
    benchmark::DoNotOptimize(ws.T_base_tool);
  }
}
BENCHMARK(BM_ForwardKinematics);

// 4×4 homogeneous transform of a rotation R and a translation p, dynamic size (heap-allocated).
Eigen::MatrixXd homogeneous(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(4, 4);
  T.topLeftCorner(3, 3) = R;
  T.topRightCorner(3, 1) = p;
  return T;
}

void BM_ForwardKinematics_Baseline(benchmark::State& state) {
  Setup& s = setup();
  std::size_t i = 0;
  for (auto _ : state) {
    const robot::JointVector& q = s.qs[i++ & 255];
    Eigen::MatrixXd T = Eigen::MatrixXd::Identity(4, 4);
    for (std::size_t k = 0; k < s.model.num_segments(); ++k) {
      const robot::Segment& seg = s.model.segment(k);
      T = T * homogeneous(seg.R_parent_joint, seg.p_parent_joint_m);
      if (seg.type == robot::JointType::kRevolute) {
        const double a = q[static_cast<Eigen::Index>(seg.joint_index)];
        T = T * homogeneous(Eigen::AngleAxisd(a, seg.axis_joint).toRotationMatrix(),
                            Eigen::Vector3d::Zero());
      }
    }
    benchmark::DoNotOptimize(T.data());
  }
}
BENCHMARK(BM_ForwardKinematics_Baseline);

void BM_GeometricJacobian(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  (void)robot::forward_kinematics(s.model, s.qs[0], ws);
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot::geometric_jacobian(s.model, ws));
    benchmark::DoNotOptimize(ws.J_base_tool.data());
  }
}
BENCHMARK(BM_GeometricJacobian);

// Forward differences of the tool pose: linear part from the positions, angular part from the
// rotation vector of R(q + h e_j) R(q)ᵀ.
void BM_GeometricJacobian_Baseline(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model), wh(s.model);
  const auto n = static_cast<Eigen::Index>(s.model.num_joints());
  robot::Jacobian J(6, n);
  constexpr double h = 1e-7;
  for (auto _ : state) {
    (void)robot::forward_kinematics(s.model, s.qs[0], ws);
    for (Eigen::Index j = 0; j < n; ++j) {
      robot::JointVector qh = s.qs[0];
      qh[j] += h;
      (void)robot::forward_kinematics(s.model, qh, wh);
      J.col(j).head<3>() = (wh.T_base_tool.translation() - ws.T_base_tool.translation()) / h;
      const Eigen::AngleAxisd d(wh.T_base_tool.linear() * ws.T_base_tool.linear().transpose());
      J.col(j).tail<3>() = d.axis() * (d.angle() / h);
    }
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_GeometricJacobian_Baseline);

void BM_GravityTorques(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  (void)robot::forward_kinematics(s.model, s.qs[0], ws);
  for (auto _ : state) {
    benchmark::DoNotOptimize(robot::gravity_torques(s.model, ws));
    benchmark::DoNotOptimize(ws.tau_gravity_nm.data());
  }
}
BENCHMARK(BM_GravityTorques);

// τ_g = ∂V/∂q by forward differences of the potential.
void BM_GravityTorques_Baseline(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  const auto n = static_cast<Eigen::Index>(s.model.num_joints());
  robot::JointVector tau(n);
  constexpr double h = 1e-7;
  for (auto _ : state) {
    (void)robot::forward_kinematics(s.model, s.qs[0], ws);
    const double v0 = robot::gravity_potential_j(s.model, ws);
    for (Eigen::Index j = 0; j < n; ++j) {
      robot::JointVector qh = s.qs[0];
      qh[j] += h;
      (void)robot::forward_kinematics(s.model, qh, ws);
      tau[j] = (robot::gravity_potential_j(s.model, ws) - v0) / h;
    }
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_GravityTorques_Baseline);

void BM_ElasticWrench(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  (void)robot::forward_kinematics(s.model, s.qs[0], ws);
  ElasticWrench w;
  for (auto _ : state) {
    benchmark::DoNotOptimize(elastic_wrench(s.gains, ws.T_base_tool, s.T_d, w));
    benchmark::DoNotOptimize(w.h_base.data());
  }
}
BENCHMARK(BM_ElasticWrench);

void BM_ElasticWrench_Baseline(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  (void)robot::forward_kinematics(s.model, s.qs[0], ws);
  robot::Vector6 h;
  for (auto _ : state) {
    const Eigen::Isometry3d& T_e = ws.T_base_tool;
    h.head<3>() = s.gains.k_translation_n_per_m.cwiseProduct(s.T_d.translation() -
                                                             T_e.translation());
    const Eigen::AngleAxisd r(T_e.linear().transpose() * s.T_d.linear());
    h.tail<3>() = T_e.linear() * s.gains.k_rotation_nm_per_rad.cwiseProduct(r.axis() * r.angle());
    benchmark::DoNotOptimize(h.data());
  }
}
BENCHMARK(BM_ElasticWrench_Baseline);

void BM_WholeTorqueComputation(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  StiffnessOutput out;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        compute_stiffness_torques(s.model, s.gains, s.qs[i++ & 255], s.qdot, s.T_d, ws, out));
    benchmark::DoNotOptimize(out.tau_nm.data());
  }
}
BENCHMARK(BM_WholeTorqueComputation);

void BM_WholeTorqueComputation_Baseline(benchmark::State& state) {
  Setup& s = setup();
  robot::RobotWorkspace ws(s.model);
  std::size_t i = 0;
  for (auto _ : state) {
    (void)robot::forward_kinematics(s.model, s.qs[i++ & 255], ws);
    (void)robot::geometric_jacobian(s.model, ws);
    (void)robot::gravity_torques(s.model, ws);
    benchmark::DoNotOptimize(ws.J_base_tool.data());
    benchmark::DoNotOptimize(ws.tau_gravity_nm.data());
  }
}
BENCHMARK(BM_WholeTorqueComputation_Baseline);

}  // namespace
}  // namespace imp::control

BENCHMARK_MAIN();
