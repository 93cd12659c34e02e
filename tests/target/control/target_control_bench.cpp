// Per-call cost of the control tick's robot and law computations on the imp_arm5 model.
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

}  // namespace
}  // namespace imp::control

BENCHMARK_MAIN();
