// Speed of one tracking frame on one core, against mesh size, with a baseline in the same run.
//
// Frames: the synthetic inflating hemisphere (R 10 → 11 cm at 0.5 Hz, a cylinder occluding
// ~30 %, ~2400 cloud points, no depth image), played forwards then backwards so the motion never
// jumps. Meshes: the built-in solid hemisphere with 5 to 17 radial layers (500 to 19 652 tets).
// Baseline: one bare FEM pass on the same mesh (rotation update, stiffness assembly, one
// matrix-vector product), BM_TrackFrame_Baseline/<layers> — the tracker's cost divided by it
// (the ratio column of `imp bench`) should stay flat if the tracker scales like the FEM. Per-frame times are thread CPU times (the machine is shared); the table
// printed at the end gives medians.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <map>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "host/fem/corotational_model.hpp"
#include "host/mesh/hemisphere_mesher.hpp"
#include "host/tracking/fem_tracker.hpp"
#include "synthetic_balloon.hpp"

namespace imp::host {
namespace {

constexpr int kFrames = 60;

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

const testing::BalloonScene& scene() {
  static const testing::BalloonScene s;
  return s;
}

const std::vector<PointCloud>& clouds() {
  static const std::vector<PointCloud> c = [] {
    std::vector<PointCloud> out;
    std::mt19937 rng(1);
    for (int k = 0; k < kFrames; ++k)
      out.push_back(make_frame(scene(), k / 30.0, false, rng).cloud);
    return out;
  }();
  return c;
}

std::size_t ping_pong(std::size_t s) {
  const std::size_t period = 2 * kFrames - 2;
  const std::size_t p = s % period;
  return p < kFrames ? p : period - p;
}

TetMesh mesh_with_layers(int layers) {
  HemisphereSpec spec;
  spec.radius_m = 0.10;
  spec.edge_length_m = kMeanEdgePerLayer * spec.radius_m / layers;
  return mesh_solid_hemisphere(spec);
}

struct Row {
  std::size_t tets = 0;
  std::vector<double> track_ms, base_ms;
  int cg = 0;
  std::size_t frames = 0;
};
std::map<int, Row>& rows() {
  static std::map<int, Row> r;
  return r;
}

void BM_TrackFrame(benchmark::State& state) {
  const int layers = static_cast<int>(state.range(0));
  const TetMesh mesh = mesh_with_layers(layers);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = scene().centre_m;
  FemTracker tracker(mesh, pose, FemTrackerConfig{});
  const CameraModel camera = scene().camera();
  // Warm up: registration and the first frames.
  for (std::size_t s = 0; s < 5; ++s)
    (void)tracker.track(clouds()[ping_pong(s)], camera);
  Row& row = rows()[layers];
  row.tets = mesh.tet_count();
  std::size_t step = 5;
  for (auto _ : state) {
    PointCloud cloud = clouds()[ping_pong(step)];
    // Monotonic capture times so the tracker's step stays 1/30 s through the ping-pong.
    cloud.capture_time_ns = static_cast<std::int64_t>(step) * 33'333'333;
    const double t0 = thread_cpu_ms();
    const TrackedFrame& out = tracker.track(cloud, camera);
    row.track_ms.push_back(thread_cpu_ms() - t0);
    row.cg += out.cg_iterations;
    ++row.frames;
    benchmark::DoNotOptimize(out.residual_rms_m);
    ++step;
  }
  state.counters["tets"] = static_cast<double>(mesh.tet_count());
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_TrackFrame_Baseline(benchmark::State& state) {
  const int layers = static_cast<int>(state.range(0));
  const TetMesh mesh = mesh_with_layers(layers);
  fem::CorotationalModel model(mesh, {});
  fem::BlockSparseMatrix k = model.pattern();
  std::vector<fem::Vec3> x(mesh.nodes), y(mesh.node_count());
  for (auto& p : x)
    p *= 1.05;
  Row& row = rows()[layers];
  for (auto _ : state) {
    const double t0 = thread_cpu_ms();
    (void)model.update_rotations(x, 3, 1e-7);
    k.set_zero();
    model.add_stiffness(k, 1.0);
    k.multiply(x, y);
    row.base_ms.push_back(thread_cpu_ms() - t0);
    benchmark::DoNotOptimize(y.data());
  }
  state.counters["tets"] = static_cast<double>(mesh.tet_count());
}

BENCHMARK(BM_TrackFrame)->Arg(5)->Arg(8)->Arg(10)->Arg(13)->Arg(17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackFrame_Baseline)->Arg(5)->Arg(8)->Arg(10)->Arg(13)->Arg(17)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace imp::host

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  // The summary goes to stderr: stdout carries the benchmark output (JSON under `imp bench`).
  std::fprintf(stderr, "\nFEM tracker, one frame, median thread CPU time (one core)\n");
  std::fprintf(stderr, "%8s %7s %10s %10s %12s %12s %8s %8s\n", "layers", "tets", "track_ms",
               "frames/s", "track_us/tet", "bare_fem_ms", "ratio", "cg/frame");
  for (const auto& [layers, row] : imp::host::rows()) {
    const double t = imp::host::median(row.track_ms);
    const double b = imp::host::median(row.base_ms);
    std::fprintf(stderr, "%8d %7zu %10.3f %10.1f %12.3f %12.3f %8.2f %8.1f\n", layers, row.tets,
                 t, t > 0 ? 1e3 / t : 0.0, 1e3 * t / static_cast<double>(row.tets), b,
                 b > 0 ? t / b : 0.0,
                 row.frames ? static_cast<double>(row.cg) / static_cast<double>(row.frames) : 0.0);
  }
  return 0;
}
