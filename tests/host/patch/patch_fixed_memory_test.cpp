// The per-frame work after configuration — DEM, patch update (DCS) and snapshot encoding —
// allocates nothing and takes no lock.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "host/dem/discrete_exponential_map.hpp"
#include "host/patch/surface_patch.hpp"
#include "host/snapshot/snapshot_builder.hpp"
#include "host/surface/sphere_cap.hpp"
#include "tests/support/alloc_guard.hpp"

namespace imp::host {
namespace {

TEST(PatchFixedMemory, UpdateAndSnapshotAllocateNothing) {
  const Eigen::Vector3d c(0.26, 0.025, 0.08);
  const TriangleMesh mesh = make_sphere_cap({c, 0.10, 0.05, 0.0025});
  std::vector<Eigen::Vector3d> normals;
  for (const auto& p : mesh.vertices) normals.push_back((p - c).normalized());
  PatchConfig config;
  config.radius_m = 0.03;
  SurfacePatch patch(mesh, normals, config, 3);
  auto state = std::make_unique<geo::PatchState>();
  auto snap = std::make_unique<proto::snapshot::Snapshot>();
  std::int64_t now = 0;
  SnapshotBuilder builder(3, [&] { return ++now; });
  std::vector<Eigen::Vector3d> p = mesh.vertices;
  ASSERT_TRUE(patch.update(p, normals, *state).ok());  // warm-up
  test::AllocationGuard guard;
  for (int k = 0; k < 50; ++k) {
    for (std::size_t v = 0; v < p.size(); ++v) p[v] = c + (mesh.vertices[v] - c) * (1.0 + 0.001 * k);
    const PatchUpdate u = patch.update(p, normals, *state);
    ASSERT_TRUE(u.ok());
    ASSERT_EQ(builder.build(*state, k, {0.9, 0.0002}, *snap), snapshot::CodecStatus::kOk);
  }
  EXPECT_EQ(guard.counts().allocations, 0U);
  EXPECT_EQ(guard.counts().locks, 0U);
}

}  // namespace
}  // namespace imp::host
