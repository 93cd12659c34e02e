// Speed of the simulator (issue: render ≥ 60 frames/s at 640×480 with the robot in view on one
// core; a 20 s stepped run with the camera at 30 Hz and physics at 1 kHz ≥ 5× faster than real
// time). Prints ms per frame and the real-time factor; run it, do not time it in a unit test:
//   build/<dir>/tests/tools/sim/sim_bench --benchmark_repetitions=3
//
// Baselines (same executable; `imp bench` prints ratio = benchmark / baseline):
//   BM_RenderFrame/N    ← BM_RenderFrame_Baseline/N: the same frame without the robot (N = 1:
//                         sensor noise on, 0: off), so the ratio is the robot's share;
//   BM_PhysicsStep      ← _Baseline: MuJoCo's kinematics update alone (set_joint_state) on the
//                         same model;
//   BM_SteppedRun20s    ← _Baseline: the same 20 s of physics steps without camera frames.
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <stdexcept>
#include <vector>

#include "tools/sim/renderer.hpp"
#include "tools/sim/simulation.hpp"
#include "tools/sim/world.hpp"

namespace {

using namespace imp::sim;

// One frame of the paper's scene at 640×480: balloon, platform, room and the arm at its
// starting pose in front of the balloon, with the full sensor model (noise, holes, dropouts).
template <bool kWithRobot>
void render_frame(benchmark::State& state) {
  Scenario sc;
  sc.camera.noise.enabled = state.range(0) != 0;
  World world(sc);
  Renderer renderer(sc.camera, sc.object, sc.scene);
  SceneState scene;
  world.scene_state(scene);
  if (!kWithRobot) scene.robot = RobotShapes{};
  imp::host::RgbdFrame frame;
  FrameGroundTruth truth;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    scene.radius_m = 0.10 + 0.0001 * static_cast<double>(seq % 100);
    renderer.render(scene, seq++, frame, truth);
    benchmark::DoNotOptimize(frame.depth.data());
  }
  state.counters["robot_px"] = static_cast<double>(truth.robot_pixels);
  state.counters["object_px"] = static_cast<double>(truth.object_pixels);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_RenderFrame(benchmark::State& state) { render_frame<true>(state); }
void BM_RenderFrame_Baseline(benchmark::State& state) { render_frame<false>(state); }
BENCHMARK(BM_RenderFrame)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFrame_Baseline)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// One physics step of the arm (no camera).
void BM_PhysicsStep(benchmark::State& state) {
  Scenario sc;
  World world(sc);
  for (auto _ : state) world.step();
}
BENCHMARK(BM_PhysicsStep)->Unit(benchmark::kMicrosecond);

void BM_PhysicsStep_Baseline(benchmark::State& state) {
  Scenario sc;
  World world(sc);
  world.step();
  const std::vector<double> q(world.joint_positions().begin(), world.joint_positions().end());
  const std::vector<double> qd(world.joint_velocities().begin(), world.joint_velocities().end());
  for (auto _ : state) world.set_joint_state(q, qd);
}
BENCHMARK(BM_PhysicsStep_Baseline)->Unit(benchmark::kMicrosecond);

// The 20 s stepped run of the paper's scenario: 20 000 physics steps, 600 camera frames, no
// perception, no log. realtime_factor = simulated seconds / wall seconds; on a shared machine
// the wall clock includes other processes' time, so realtime_factor_cpu divides by this
// thread's CPU time instead (what one free core would take).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BM_SteppedRun20s(benchmark::State& state) {
  Scenario sc;
  sc.run.duration_s = 20.0;
  double wall = 0.0;
  double cpu = 0.0;
  for (auto _ : state) {
    Simulation sim(sc);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    sim.run();
    cpu += thread_cpu_s() - c0;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(sim.frames_rendered());
  }
  const double simulated = 20.0 * static_cast<double>(state.iterations());
  state.counters["realtime_factor"] = simulated / wall;
  state.counters["realtime_factor_cpu"] = simulated / cpu;
}
BENCHMARK(BM_SteppedRun20s)->Iterations(1)->Unit(benchmark::kSecond);

// The physics of the same 20 s alone: the arm's steps without camera frames or rendering.
void BM_SteppedRun20s_Baseline(benchmark::State& state) {
  Scenario sc;
  for (auto _ : state) {
    World world(sc);
    const std::int64_t steps = 20 * 1'000'000'000LL / world.timestep_ns();
    try {
      for (std::int64_t i = 0; i < steps; ++i) world.step();
    } catch (const std::runtime_error& e) {
      state.SkipWithError(e.what());
      return;
    }
    benchmark::DoNotOptimize(world.now_ns());
  }
}
BENCHMARK(BM_SteppedRun20s_Baseline)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
