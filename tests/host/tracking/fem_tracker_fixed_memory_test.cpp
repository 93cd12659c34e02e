// After the buffers have grown to the largest cloud seen, FemTracker::track() neither allocates
// nor locks (the pipeline's tracking thread runs it every frame).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "host/mesh/hemisphere_mesher.hpp"
#include "host/tracking/fem_tracker.hpp"
#include "synthetic_balloon.hpp"
#include "tests/support/alloc_guard.hpp"

namespace imp::host {
namespace {

// Both readings of the data term: the tangent plane (the default) and the curvature-corrected
// one of the dry run's pipeline.
class FemTrackerFixedMemory : public ::testing::TestWithParam<bool> {};

TEST_P(FemTrackerFixedMemory, TrackingFramesAllocateNothingOnceWarm) {
  FemTrackerConfig config;
  config.curvature_correction = GetParam();
  const testing::BalloonScene scene;
  std::mt19937 rng(2);
  std::vector<testing::SyntheticFrame> frames;
  for (int k = 0; k < 12; ++k)
    frames.push_back(make_frame(scene, k / 30.0, true, rng));
  HemisphereSpec spec;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = scene.centre_m;
  FemTracker tracker(mesh_solid_hemisphere(spec), pose, config);
  const CameraModel camera = scene.camera();
  std::int64_t t_ns = 0;
  const auto run = [&](const testing::SyntheticFrame& f) {
    PointCloud c = f.cloud;  // copied outside the guard below
    c.capture_time_ns = (t_ns += 33'333'333);
    return c;
  };
  for (const auto& f : frames)
    (void)tracker.track(run(f), camera, f.depth);  // warm-up
  std::vector<PointCloud> clouds;
  for (auto it = frames.rbegin(); it != frames.rend(); ++it)
    clouds.push_back(run(*it));
  std::size_t k = 0;
  imp::test::GuardCounts counts;
  {
    imp::test::AllocationGuard guard;
    for (auto it = frames.rbegin(); it != frames.rend(); ++it, ++k) {
      const TrackedFrame& out = tracker.track(clouds[k], camera, it->depth);
      if (out.status != TrackStatus::kTracked) break;
    }
    counts = guard.counts();
  }
  EXPECT_EQ(k, frames.size());
  EXPECT_EQ(counts.allocations, 0u);
  EXPECT_EQ(counts.locks, 0u);
  // Empty and bad frames too.
  {
    const PointCloud empty;
    imp::test::AllocationGuard guard;
    (void)tracker.track(empty, camera);
    EXPECT_EQ(guard.counts().allocations, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(DataTerm, FemTrackerFixedMemory, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? "CurvatureCorrected" : "TangentPlane";
                         });

}  // namespace
}  // namespace imp::host
