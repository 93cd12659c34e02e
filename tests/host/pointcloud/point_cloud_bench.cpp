// Point-cloud stage cost per frame on the ray-cast 640×480 balloon scene (the arm in front):
// the whole stage with the default configuration, its steps switched on one by one, and the
// PCL k-d tree outlier search beside the default grid search. Read the CPU column (ms/frame).
#include <benchmark/benchmark.h>

#include "host/pointcloud/point_cloud.hpp"
#include "tests/host/segmentation/synthetic_scene.hpp"

namespace imp::host {
namespace {

const test::SyntheticFrame& scene_frame() {
  static const test::SyntheticFrame f = [] {
    test::SyntheticScene sc;
    sc.robot = test::default_arm(sc, 0.03, -0.3);
    return test::render(sc);
  }();
  return f;
}

void run(benchmark::State& state, const PointCloudConfig& config) {
  const test::SyntheticFrame& f = scene_frame();
  PointCloudBuilder builder(config);
  PointCloud cloud;
  PointCloudStats st;
  for (auto _ : state) {
    st = builder.build(f.frame, f.object, cloud);
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.counters["pixels"] = static_cast<double>(st.back_projected);
  state.counters["points"] = static_cast<double>(cloud.size());
}

void BM_BackProjectionOnly(benchmark::State& state) {
  PointCloudConfig c;
  c.voxel_size_m = 0.0;
  c.outlier_neighbours = 0;
  run(state, c);
}
BENCHMARK(BM_BackProjectionOnly)->Unit(benchmark::kMillisecond);

void BM_WithVoxelFilter(benchmark::State& state) {
  PointCloudConfig c;
  c.outlier_neighbours = 0;
  run(state, c);
}
BENCHMARK(BM_WithVoxelFilter)->Unit(benchmark::kMillisecond);

void BM_FullStageDefaultConfig(benchmark::State& state) {
  run(state, PointCloudConfig{});
}
BENCHMARK(BM_FullStageDefaultConfig)->Unit(benchmark::kMillisecond);

// The same with PCL's StatisticalOutlierRemoval (FLANN k-d tree) in place of the grid search.
void BM_FullStageKdTreeOutliers(benchmark::State& state) {
  PointCloudConfig c;
  c.outlier_search = PointCloudConfig::OutlierSearch::kKdTree;
  run(state, c);
}
BENCHMARK(BM_FullStageKdTreeOutliers)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace imp::host

BENCHMARK_MAIN();
