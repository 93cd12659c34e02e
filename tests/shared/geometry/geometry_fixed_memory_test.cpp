// 10⁶ queries on the control path — lookup, map, shade, frame, path sample, inverse map — with
// the allocation and lock guard armed: none may allocate or lock.
#include <gtest/gtest.h>

#include <cmath>

#include "shared/geometry/inverse_map.hpp"
#include "shared/geometry/surface_map.hpp"
#include "shared/paths/path_builders.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/patch_fixtures.hpp"

namespace imp::geo {
namespace {

TEST(GeometryFixedMemory, AMillionQueriesAllocateNothingAndTakeNoLock) {
  auto f = test::make_sphere_cap_patch(0.10, 0.035, 0.0015, Vec3(0.26, 0.025, 0.08));
  const PatchView v = f->view();
  auto path = std::make_unique<paths::Path>();
  ASSERT_EQ(paths::build_combined(Vec2::Zero(), 0.025, std::vector<double>{0.0, 1.0, 2.0}, 0.05,
                                  0.03, *path),
            paths::PathError::kOk);
  auto ws = std::make_unique<InverseMapWorkspace>();
  paths::PathCursor cursor;
  TriangleIndex hint = kNoTriangle, inv_hint = kNoTriangle;
  double checksum = 0;
  {
    test::AllocationGuard guard;
    for (int i = 0; i < 1'000'000; ++i) {
      const double t = i * 0.005;
      const paths::PathSample s = paths::sample(*path, t, cursor);
      const Space space = (i % 2) ? Space::kDcs : Space::kScs;
      // A long jump every 1000 ticks exercises the grid fallback, every 5000 the clamp.
      const Vec2 p = (i % 5000 == 0) ? Vec2(0.2, 0.0) : (i % 1000 == 0 ? -s.point : s.point);
      const Location loc = locate(v.canonical(space), p, hint);
      hint = loc.triangle;
      const Pose pose = surface_pose(v, space, loc, s.offset_m, TangentGroup::kPrincipal, 0.1);
      const Vec2 q = map_between(v, Space::kScs, p, hint);
      checksum += pose.position.x() + pose.rotation(0, 0) + q.x();
      if (i % 100 == 0) {
        const InverseResult r = invert_surface_point(v, pose.position, inv_hint, *ws);
        inv_hint = r.triangle;
        checksum += r.offset_m;
      }
    }
    EXPECT_EQ(guard.counts().allocations, 0u);
    EXPECT_EQ(guard.counts().frees, 0u);
    EXPECT_EQ(guard.counts().locks, 0u);
  }
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
}  // namespace imp::geo
