#include "shared/geometry/inverse_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shared/paths/path_builders.hpp"
#include "tests/support/patch_fixtures.hpp"

namespace imp::geo {
namespace {

TEST(InverseMap, InvertsOffsetPointsAlongTheShadedNormal) {
  auto f = test::make_grid_patch(30, 26, 0.07, 0.25, 21);
  const PatchView v = f->view();
  auto ws = std::make_unique<InverseMapWorkspace>();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.03, 0.03), off(-0.02, 0.04);
  double worst_uv = 0, worst_d = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec2 p(u(rng), u(rng));
    const double d = off(rng);
    const Location loc = locate(v.canonical(Space::kScs), p, kNoTriangle);
    ASSERT_TRUE(loc.inside);
    const Vec3 x = surface_pose(v, Space::kScs, loc, d, TangentGroup::kAxisAligned, 0).position;
    const InverseResult r = invert_surface_point(v, x, (i % 2) ? loc.triangle : kNoTriangle, *ws);
    ASSERT_TRUE(r.ok);
    ASSERT_TRUE(r.inside);
    worst_uv = std::max(worst_uv, (r.uv_scs - p).norm());
    worst_d = std::max(worst_d, std::abs(r.offset_m - d));
  }
  EXPECT_LE(worst_uv, 1e-9);
  EXPECT_LE(worst_d, 1e-9);
}

TEST(InverseMap, DemonstrationRoundTripReturnsToTheScsPath) {
  // An SCS path mapped to physical at an offset (a "demonstration"), then recorded back through
  // the inverse map searching from the previous triangle, as the TEACH mode does.
  auto f = test::make_sphere_cap_patch(0.11, 0.035, 0.003, Vec3(0.26, 0.025, 0.08));
  const PatchView v = f->view();
  auto path = std::make_unique<paths::Path>();
  ASSERT_EQ(paths::build_spiral(Vec2::Zero(), 0.002, 0.028, 3.0, 0.02, 0.0, *path),
            paths::PathError::kOk);
  auto ws = std::make_unique<InverseMapWorkspace>();
  paths::PathCursor cursor;
  TriangleIndex hint_fwd = kNoTriangle, hint_inv = kNoTriangle;
  double worst = 0;
  int searched_max = 0;
  for (double t = 0; t < path->duration_s; t += 0.005) {
    const paths::PathSample s = paths::sample(*path, t, cursor);
    const double d = 0.03 * std::cos(t);  // hovering and pressing
    const Location loc = locate(v.canonical(Space::kScs), s.point, hint_fwd);
    hint_fwd = loc.triangle;
    const Vec3 x = surface_pose(v, Space::kScs, loc, d, TangentGroup::kAxisAligned, 0).position;
    const InverseResult r = invert_surface_point(v, x, hint_inv, *ws);
    ASSERT_TRUE(r.ok);
    if (hint_inv != kNoTriangle) searched_max = std::max<int>(searched_max, r.triangles_searched);
    hint_inv = r.triangle;
    worst = std::max({worst, (r.uv_scs - s.point).norm(), std::abs(r.offset_m - d)});
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(searched_max, static_cast<int>(kMaxInverseSearch));
}

TEST(InverseMap, NonFiniteInputIsRejected) {
  auto f = test::make_grid_patch(4, 4, 0.05, 0.1, 2);
  auto ws = std::make_unique<InverseMapWorkspace>();
  const InverseResult r =
      invert_surface_point(f->view(), Vec3(std::nan(""), 0, 0), kNoTriangle, *ws);
  EXPECT_FALSE(r.ok);
}

TEST(ClosestPoint, CoversEveryVoronoiRegionOfATriangle) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  Vec3 bary;
  EXPECT_EQ(closest_point_on_triangle(a, b, c, Vec3(-1, -1, 1), &bary), a);
  EXPECT_EQ(closest_point_on_triangle(a, b, c, Vec3(2, -0.5, 0), &bary), b);
  EXPECT_EQ(closest_point_on_triangle(a, b, c, Vec3(-0.5, 3, 0), &bary), c);
  EXPECT_LT((closest_point_on_triangle(a, b, c, Vec3(0.5, -1, 2), &bary) - Vec3(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle(a, b, c, Vec3(1, 1, 0), &bary) - Vec3(0.5, 0.5, 0)).norm(), 1e-15);
  EXPECT_LT((closest_point_on_triangle(a, b, c, Vec3(0.2, 0.3, 5), &bary) - Vec3(0.2, 0.3, 0)).norm(), 1e-15);
  EXPECT_LT((bary - Vec3(0.5, 0.2, 0.3)).norm(), 1e-15);
}

}  // namespace
}  // namespace imp::geo
