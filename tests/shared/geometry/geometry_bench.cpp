// Per-tick cost of the canonical-space queries on the largest patch the capacities allow.
//
// The patch: a sphere cap (R = 10 cm) out to 3.4 cm with ~0.96 mm edges — 4015
// vertices and 7 800 triangles (a disc with at most 4096 vertices cannot hold the 8192-triangle
// capacity: T = 2V − B − 2). The point moves along a circle of radius 2.5 cm at 5 cm/s sampled at
// 200 Hz (0.25 mm per tick), as in the paper's circular task.
//
// Every benchmark has a baseline in the same executable (`imp bench`: ratio = benchmark /
// baseline, below 1 = faster than the reference):
//   BM_TickQuery, BM_GridFallback, BM_OutsideClamp  ← _Baseline: the same queries answered by
//       locate_brute_force() (every triangle, then every boundary edge) on the same mesh;
//   BM_BuildDcsGrid   ← _Baseline: one pass computing every triangle's DCS bounding box, the
//       least work any spatial index over the triangles has to do;
//   BM_InverseMapStep ← _Baseline: the same inversion without a hint (searches every triangle,
//       as on the first sample of a recording).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "shared/geometry/inverse_map.hpp"
#include "shared/geometry/surface_map.hpp"
#include "shared/paths/path_builders.hpp"
#include "tests/support/patch_fixtures.hpp"

namespace imp::geo {
namespace {

const test::PatchFixture& big_patch() {
  static const std::unique_ptr<test::PatchFixture> f =
      test::make_sphere_cap_patch(0.10, 0.034, 0.000958, Vec3(0.26, 0.025, 0.08));
  return *f;
}

bool patch_ok(benchmark::State& state) {
  if (big_patch().topology.triangle_count > 0) return true;
  state.SkipWithError("the benchmark patch exceeds the capacities");
  return false;
}

template <bool kBruteForce>
void tick_query(benchmark::State& state) {
  if (!patch_ok(state)) return;
  const auto& f = big_patch();
  const PatchView v = f.view();
  paths::Path path;
  (void)paths::build_circle(Vec2::Zero(), 0.025, 0.05, 0.0, false, 0.03, path);
  paths::PathCursor cursor;
  TriangleIndex hint = kNoTriangle;
  double t = 0;
  for (auto _ : state) {
    const paths::PathSample s = paths::sample(path, t, cursor);
    const Location loc = kBruteForce ? locate_brute_force(v.canonical(Space::kDcs), s.point)
                                     : locate(v.canonical(Space::kDcs), s.point, hint);
    hint = loc.triangle;
    const Pose pose = surface_pose(v, Space::kDcs, loc, s.offset_m, TangentGroup::kAxisAligned, 0);
    benchmark::DoNotOptimize(pose);
    t += 0.005;
  }
  state.counters["triangles"] = f.topology.triangle_count;
  state.counters["vertices"] = f.topology.vertex_count;
}
void BM_TickQuery(benchmark::State& state) { tick_query<false>(state); }
void BM_TickQuery_Baseline(benchmark::State& state) { tick_query<true>(state); }
BENCHMARK(BM_TickQuery);
BENCHMARK(BM_TickQuery_Baseline);

// The fallback: every query jumps to a random point, so the walk gives up and the grid answers.
template <bool kBruteForce>
void grid_fallback(benchmark::State& state) {
  if (!patch_ok(state)) return;
  const auto& f = big_patch();
  const CanonicalMesh m = f.view().canonical(Space::kDcs);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.024, 0.024);
  std::vector<Vec2> pts(4096);
  for (auto& p : pts) p = Vec2(u(rng), u(rng));
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec2& p = pts[i++ & 4095];
    const Location loc = kBruteForce ? locate_brute_force(m, p) : locate(m, p, 0);
    benchmark::DoNotOptimize(loc);
  }
}
void BM_GridFallback(benchmark::State& state) { grid_fallback<false>(state); }
void BM_GridFallback_Baseline(benchmark::State& state) { grid_fallback<true>(state); }
BENCHMARK(BM_GridFallback);
BENCHMARK(BM_GridFallback_Baseline);

// The worst case of the fallback: a point outside the patch after a failed walk — grid miss and
// a scan of every boundary edge.
template <bool kBruteForce>
void outside_clamp(benchmark::State& state) {
  if (!patch_ok(state)) return;
  const auto& f = big_patch();
  const CanonicalMesh m = f.view().canonical(Space::kDcs);
  double a = 0;
  for (auto _ : state) {
    const Vec2 p = 0.05 * Vec2(std::cos(a), std::sin(a));
    const Location loc = kBruteForce ? locate_brute_force(m, p) : locate(m, p, 0);
    benchmark::DoNotOptimize(loc);
    a += 0.01;
  }
}
void BM_OutsideClamp(benchmark::State& state) { outside_clamp<false>(state); }
void BM_OutsideClamp_Baseline(benchmark::State& state) { outside_clamp<true>(state); }
BENCHMARK(BM_OutsideClamp);
BENCHMARK(BM_OutsideClamp_Baseline);

// The DCS grid is rebuilt for every snapshot (off the control thread).
void BM_BuildDcsGrid(benchmark::State& state) {
  if (!patch_ok(state)) return;
  const auto& f = big_patch();
  auto grid = std::make_unique<TriangleGrid>();
  for (auto _ : state) {
    benchmark::DoNotOptimize(build_triangle_grid(f.topology, f.state.uv_dcs.data(), *grid));
  }
}
BENCHMARK(BM_BuildDcsGrid);

void BM_BuildDcsGrid_Baseline(benchmark::State& state) {
  if (!patch_ok(state)) return;
  const auto& f = big_patch();
  const std::size_t n = f.topology.triangle_count;
  std::vector<Vec2> lo(n), hi(n);
  for (auto _ : state) {
    const Vec2* uv = f.state.uv_dcs.data();
    for (std::size_t k = 0; k < n; ++k) {
      const Triangle& t = f.topology.triangles[k];
      lo[k] = uv[t[0]].cwiseMin(uv[t[1]]).cwiseMin(uv[t[2]]);
      hi[k] = uv[t[0]].cwiseMax(uv[t[1]]).cwiseMax(uv[t[2]]);
    }
    benchmark::DoNotOptimize(lo.data());
    benchmark::DoNotOptimize(hi.data());
  }
}
BENCHMARK(BM_BuildDcsGrid_Baseline);

template <bool kNoHint>
void inverse_map_step(benchmark::State& state) {
  if (!patch_ok(state)) return;
  const auto& f = big_patch();
  const PatchView v = f.view();
  auto ws = std::make_unique<InverseMapWorkspace>();
  TriangleIndex hint = kNoTriangle;
  double a = 0;
  for (auto _ : state) {
    const Vec2 p = 0.02 * Vec2(std::cos(a), std::sin(a));
    const Location loc = locate(v.canonical(Space::kScs), p, kNoTriangle);
    const Vec3 x = surface_position(v, loc.triangle, loc.bary) + 0.03 * shaded_normal(v, loc.triangle, loc.bary);
    const InverseResult r = invert_surface_point(v, x, kNoHint ? kNoTriangle : hint, *ws);
    hint = r.triangle;
    benchmark::DoNotOptimize(r);
    a += 0.0125;
  }
}
void BM_InverseMapStep(benchmark::State& state) { inverse_map_step<false>(state); }
void BM_InverseMapStep_Baseline(benchmark::State& state) { inverse_map_step<true>(state); }
BENCHMARK(BM_InverseMapStep);
BENCHMARK(BM_InverseMapStep_Baseline);

}  // namespace
}  // namespace imp::geo

BENCHMARK_MAIN();
