// Point-cloud stage cost per frame on the ray-cast 640×480 balloon scene (the arm in front):
// the whole stage with the default configuration, its steps switched on one by one, and the
// PCL k-d tree outlier search beside the default grid search. Read the CPU column (ms/frame).
//
// The baseline of every row is the first step alone, back-projection of the object's pixels
// (BM_PointCloud_Baseline); `imp bench` prints ratio = stage / back-projection:
//   BM_PointCloud/WithVoxelFilter     back-projection + voxel filter;
//   BM_PointCloud/FullStageDefault    the whole stage, default configuration (grid outliers);
//   BM_PointCloud/FullStageKdTree     the same with PCL's k-d tree outlier search.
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

enum class Stage { kWithVoxelFilter, kFullStageDefault, kFullStageKdTree };

// Back-projection only: no voxel filter, no outlier removal.
void BM_PointCloud_Baseline(benchmark::State& state) {
  PointCloudConfig c;
  c.voxel_size_m = 0.0;
  c.outlier_neighbours = 0;
  run(state, c);
}
BENCHMARK(BM_PointCloud_Baseline)->Unit(benchmark::kMillisecond);

void BM_PointCloud(benchmark::State& state, Stage stage) {
  PointCloudConfig c;
  switch (stage) {
    case Stage::kWithVoxelFilter:
      c.outlier_neighbours = 0;
      break;
    case Stage::kFullStageDefault:
      break;
    case Stage::kFullStageKdTree:
      // PCL's StatisticalOutlierRemoval (FLANN k-d tree) in place of the grid search.
      c.outlier_search = PointCloudConfig::OutlierSearch::kKdTree;
      break;
  }
  run(state, c);
}
BENCHMARK_CAPTURE(BM_PointCloud, WithVoxelFilter, Stage::kWithVoxelFilter)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PointCloud, FullStageDefault, Stage::kFullStageDefault)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PointCloud, FullStageKdTree, Stage::kFullStageKdTree)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace imp::host

BENCHMARK_MAIN();
