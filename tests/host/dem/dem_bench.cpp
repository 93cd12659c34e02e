// Cost of one Discrete Exponential Map on a ~1000-vertex patch (DESIGN.md §9: ≥ 5000 patches/s),
// beside two baselines measured in the same run on the same mesh:
//   BM_Dem_Baseline       plain Dijkstra edge-length distances with std::priority_queue (the
//                         cheapest "geodesic" a DEM can be compared with);
//   BM_VertexNormals      the angle-weighted vertex normals the pipeline computes every frame,
//                         with its own baseline BM_VertexNormals_Baseline: the plain
//                         area-weighted normals (sum of the face cross products, normalised);
//   BM_FittedNormals      the patch normals fitted over two rings (host/surface/fitted_normals),
//                         beside BM_FittedNormals_Baseline: the angle-weighted normals they
//                         start from (the ratio is the fit's cost in units of those).
// Read `patches_per_s` (items per second); `imp bench` pairs BM_Dem with BM_Dem_Baseline and
// BM_VertexNormals with BM_VertexNormals_Baseline (ratio = benchmark / baseline).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <vector>

#include "host/dem/discrete_exponential_map.hpp"
#include "host/dem/mesh_adjacency.hpp"
#include "host/surface/fitted_normals.hpp"
#include "host/surface/sphere_cap.hpp"
#include "host/surface/vertex_normals.hpp"

namespace imp::dem {
namespace {

struct Patch {
  host::TriangleMesh mesh;
  std::vector<Vec3> normals;
  MeshAdjacency adjacency;
};

const Patch& patch() {
  static const Patch p = [] {
    Patch q;
    // R = 10 cm, geodesic radius 3 cm, 1.75 mm edges: 981 vertices.
    q.mesh = host::make_sphere_cap({Vec3(0.26, 0.025, 0.08), 0.10, 0.03, 0.00175});
    q.normals.resize(q.mesh.vertices.size());
    host::compute_vertex_normals(q.mesh, q.normals);
    q.adjacency = MeshAdjacency(q.mesh.vertices.size(), q.mesh.triangles);
    return q;
  }();
  return p;
}

void BM_Dem(benchmark::State& state) {
  const Patch& p = patch();
  DemWorkspace ws(p.mesh.vertices.size());
  for (auto _ : state) {
    const DemStatus s = compute_dem(p.adjacency, p.mesh.vertices, p.normals, {0, Vec3::UnitX()},
                                    std::numeric_limits<double>::infinity(), ws);
    if (s != DemStatus::kOk) state.SkipWithError("DEM failed");
    benchmark::DoNotOptimize(ws.uv().data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["vertices"] = static_cast<double>(p.mesh.vertices.size());
  state.counters["patches_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Dem)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_Dem_Baseline(benchmark::State& state) {
  const Patch& p = patch();
  const std::size_t n = p.mesh.vertices.size();
  std::vector<double> dist(n);
  using Item = std::pair<double, std::int32_t>;
  std::vector<Item> storage;
  storage.reserve(8 * n);
  for (auto _ : state) {
    std::fill(dist.begin(), dist.end(), std::numeric_limits<double>::infinity());
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap(std::greater<>{},
                                                                      std::move(storage));
    dist[0] = 0.0;
    heap.emplace(0.0, 0);
    while (!heap.empty()) {
      const auto [d, v] = heap.top();
      heap.pop();
      const auto vi = static_cast<std::size_t>(v);
      if (d > dist[vi]) continue;
      for (const std::int32_t q : p.adjacency.neighbours(vi)) {
        const auto qi = static_cast<std::size_t>(q);
        const double nd = d + (p.mesh.vertices[qi] - p.mesh.vertices[vi]).norm();
        if (nd < dist[qi]) {
          dist[qi] = nd;
          heap.emplace(nd, q);
        }
      }
    }
    benchmark::DoNotOptimize(dist.data());
    storage = std::vector<Item>();
    storage.reserve(8 * n);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["patches_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Dem_Baseline)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_VertexNormals(benchmark::State& state) {
  const Patch& p = patch();
  std::vector<Vec3> normals(p.mesh.vertices.size());
  for (auto _ : state) {
    host::compute_vertex_normals(p.mesh, normals);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VertexNormals)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_VertexNormals_Baseline(benchmark::State& state) {
  const Patch& p = patch();
  std::vector<Vec3> normals(p.mesh.vertices.size());
  for (auto _ : state) {
    std::fill(normals.begin(), normals.end(), Vec3::Zero());
    for (const auto& t : p.mesh.triangles) {
      const auto a = static_cast<std::size_t>(t[0]);
      const auto b = static_cast<std::size_t>(t[1]);
      const auto c = static_cast<std::size_t>(t[2]);
      const Vec3 n = (p.mesh.vertices[b] - p.mesh.vertices[a])
                         .cross(p.mesh.vertices[c] - p.mesh.vertices[a]);
      normals[a] += n;
      normals[b] += n;
      normals[c] += n;
    }
    for (Vec3& n : normals) n.normalize();
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VertexNormals_Baseline)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_FittedNormals(benchmark::State& state) {
  const Patch& p = patch();
  const host::FittedNormals fit(p.mesh.vertices.size(), p.mesh.triangles, 2);
  std::vector<Vec3> normals(p.mesh.vertices.size());
  for (auto _ : state) {
    (void)fit.compute(p.mesh.vertices, p.normals, normals);
    benchmark::DoNotOptimize(normals.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["vertices"] = static_cast<double>(p.mesh.vertices.size());
}
BENCHMARK(BM_FittedNormals)->Repetitions(5)->ReportAggregatesOnly(true);

// Its baseline is the angle-weighted normals it starts from: BM_VertexNormals under a second name.
BENCHMARK(BM_VertexNormals)
    ->Name("BM_FittedNormals_Baseline")
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace imp::dem

BENCHMARK_MAIN();
