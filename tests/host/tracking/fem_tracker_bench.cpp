// Speed of one tracking frame on one core, against mesh size, with a baseline in the same run.
//
// Frames: the synthetic inflating hemisphere (R 10 → 11 cm at 0.5 Hz, a cylinder occluding
// ~30 %, ~2400 cloud points, no depth image), played forwards then backwards so the motion never
// jumps. Meshes: the built-in solid hemisphere with 5 to 17 radial layers (500 to 19 652 tets).
// Baseline: one bare FEM pass on the same mesh (rotation update, stiffness assembly, one
// matrix-vector product), BM_TrackFrame_Baseline/<layers> — the tracker's cost divided by it
// (the ratio column of `imp bench`) should stay flat if the tracker scales like the FEM.
// Per-frame times are thread CPU times (the machine is shared), the tracker on one thread
// (FemTrackerConfig::threads = 1); the table printed at the end gives medians.
//
// Shared loops: BM_TrackFrameShared/<layers> is the same frame with threads = 2 (a helper
// thread joins the element loops and matrix products, rt::WorkSharing) and its baseline
// BM_TrackFrameShared_Baseline/<layers> the same with threads = 1, both in wall time (the
// helper's CPU time is not the caller's); ratio < 1 is the speed-up a free second core gives.
// Their results are bit-identical (tests/host/tracking/fem_tracker_test.cpp).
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
  std::vector<double> wall_ms[2];  // [threads − 1]: BM_TrackFrameShared(_Baseline)
  int cg = 0;
  std::size_t frames = 0;
};
std::map<int, Row>& rows() {
  static std::map<int, Row> r;
  return r;
}

double wall_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

FemTrackerConfig with_threads(int threads) {
  FemTrackerConfig c;
  c.threads = threads;
  return c;
}

// The frames of the ping-pong sequence, timed per frame with `clock` into `times`.
template <class Clock>
void track_frames(benchmark::State& state, FemTracker& tracker, Clock clock,
                  std::vector<double>& times, Row* row) {
  const CameraModel camera = scene().camera();
  // Warm up: registration and the first frames.
  for (std::size_t s = 0; s < 5; ++s)
    (void)tracker.track(clouds()[ping_pong(s)], camera);
  std::size_t step = 5;
  for (auto _ : state) {
    PointCloud cloud = clouds()[ping_pong(step)];
    // Monotonic capture times so the tracker's step stays 1/30 s through the ping-pong.
    cloud.capture_time_ns = static_cast<std::int64_t>(step) * 33'333'333;
    const double t0 = clock();
    const TrackedFrame& out = tracker.track(cloud, camera);
    times.push_back(clock() - t0);
    if (row != nullptr) {
      row->cg += out.cg_iterations;
      ++row->frames;
    }
    benchmark::DoNotOptimize(out.residual_rms_m);
    ++step;
  }
}

void BM_TrackFrame(benchmark::State& state) {
  const int layers = static_cast<int>(state.range(0));
  const TetMesh mesh = mesh_with_layers(layers);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = scene().centre_m;
  FemTracker tracker(mesh, pose, with_threads(1));
  Row& row = rows()[layers];
  row.tets = mesh.tet_count();
  track_frames(state, tracker, thread_cpu_ms, row.track_ms, &row);
  state.counters["tets"] = static_cast<double>(mesh.tet_count());
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

template <int kThreads>
void BM_TrackFrameSharedImpl(benchmark::State& state) {
  const int layers = static_cast<int>(state.range(0));
  const TetMesh mesh = mesh_with_layers(layers);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = scene().centre_m;
  FemTracker tracker(mesh, pose, with_threads(kThreads));
  Row& row = rows()[layers];
  row.tets = mesh.tet_count();
  track_frames(state, tracker, wall_ms, row.wall_ms[kThreads - 1], nullptr);
  state.counters["tets"] = static_cast<double>(mesh.tet_count());
  state.counters["threads"] = kThreads;
}
void BM_TrackFrameShared(benchmark::State& state) { BM_TrackFrameSharedImpl<2>(state); }
void BM_TrackFrameShared_Baseline(benchmark::State& state) { BM_TrackFrameSharedImpl<1>(state); }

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
BENCHMARK(BM_TrackFrameShared)->Arg(8)->Arg(13)->Arg(17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackFrameShared_Baseline)->Arg(8)->Arg(13)->Arg(17)->Unit(benchmark::kMillisecond);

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
  std::fprintf(stderr, "\nFEM tracker, one frame, median wall time: the loops shared with a helper "
                       "thread (threads = 2) against the tracker alone (threads = 1)\n");
  std::fprintf(stderr, "%8s %7s %12s %12s %8s\n", "layers", "tets", "1 thread ms", "2 threads ms",
               "ratio");
  for (const auto& [layers, row] : imp::host::rows()) {
    if (row.wall_ms[0].empty() || row.wall_ms[1].empty()) continue;
    const double one = imp::host::median(row.wall_ms[0]);
    const double two = imp::host::median(row.wall_ms[1]);
    std::fprintf(stderr, "%8d %7zu %12.3f %12.3f %8.2f\n", layers, row.tets, one, two,
                 one > 0 ? two / one : 0.0);
  }
  return 0;
}
