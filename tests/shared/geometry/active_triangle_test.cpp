#include "shared/geometry/active_triangle.hpp"
#include "shared/geometry/surface_map.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/support/patch_fixtures.hpp"

namespace imp::geo {
namespace {

// Random query points: uniform over the bounding box grown by 20% (some outside the patch),
// points on edges (as computed in floating point), exact vertices.
Vec2 random_query(const CanonicalMesh& m, std::mt19937& rng, int kind) {
  const PatchTopology& t = *m.topology;
  std::uniform_int_distribution<std::uint32_t> tri(0, t.triangle_count - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (kind == 0) {
    Vec2 lo = m.uv[0], hi = m.uv[0];
    for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
      lo = lo.cwiseMin(m.uv[v]);
      hi = hi.cwiseMax(m.uv[v]);
    }
    const Vec2 c = 0.5 * (lo + hi), h = 0.6 * (hi - lo);
    return c + Vec2((2 * unit(rng) - 1) * h.x(), (2 * unit(rng) - 1) * h.y());
  }
  const Triangle& k = t.triangles[tri(rng)];
  if (kind == 1) {
    const int e = static_cast<int>(rng() % 3);
    const double s = unit(rng);
    return s * m.uv[k[static_cast<std::size_t>(e)]] + (1 - s) * m.uv[k[static_cast<std::size_t>((e + 1) % 3)]];
  }
  return m.uv[k[rng() % 3]];
}

void expect_same(const Location& a, const Location& b, const Vec2& p) {
  ASSERT_EQ(a.triangle, b.triangle) << "p = " << p.transpose();
  ASSERT_EQ(a.inside, b.inside) << "p = " << p.transpose();
  ASSERT_EQ(a.bary, b.bary) << "p = " << p.transpose();
  ASSERT_EQ(a.point, b.point) << "p = " << p.transpose();
}

class ActiveTriangle : public ::testing::TestWithParam<Space> {
 protected:
  void SetUp() override { f_ = test::make_grid_patch(26, 22, 0.08, 0.25, 11); }
  CanonicalMesh mesh() const { return f_->view().canonical(GetParam()); }
  std::unique_ptr<test::PatchFixture> f_;
};

TEST_P(ActiveTriangle, AgreesWithBruteForceOnAHundredThousandQueries) {
  const CanonicalMesh m = mesh();
  std::mt19937 rng(2024);
  std::uniform_int_distribution<TriangleIndex> hint_of(
      -1, static_cast<TriangleIndex>(m.topology->triangle_count) - 1);
  int inside = 0, outside = 0;
  for (int i = 0; i < 100'000; ++i) {
    const Vec2 p = random_query(m, rng, i % 3);
    const Location fast = locate(m, p, hint_of(rng));
    const Location ref = locate_brute_force(m, p);
    expect_same(fast, ref, p);
    (fast.inside ? inside : outside)++;
    ASSERT_NEAR(fast.bary.sum(), 1.0, 1e-15);
    ASSERT_GE(fast.bary.minCoeff(), 0.0);
  }
  EXPECT_GT(inside, 80'000);
  EXPECT_GT(outside, 3'000);
}

TEST_P(ActiveTriangle, EdgeAndVertexTiesGoToTheSmallestContainingTriangle) {
  const CanonicalMesh m = mesh();
  // Every vertex: all triangles of its fan contain it; the answer must be the fan's minimum.
  for (std::uint32_t v = 0; v < m.topology->vertex_count; ++v) {
    const std::uint16_t first = m.index->fan[m.index->fan_begin[v]];
    for (std::uint32_t f = m.index->fan_begin[v]; f < m.index->fan_begin[v + 1]; ++f) {
      const Location loc = locate(m, m.uv[v], m.index->fan[f]);
      ASSERT_TRUE(loc.inside);
      ASSERT_EQ(loc.triangle, first) << "vertex " << v;
    }
  }
}

TEST_P(ActiveTriangle, WalkIsShortForAPointMovingAtTickRate) {
  const CanonicalMesh m = mesh();
  // 5 cm/s at 200 Hz is 0.25 mm per tick: the walk should end within a couple of steps.
  TriangleIndex hint = kNoTriangle;
  int grid_uses = 0, max_steps = 0;
  for (int i = 0; i < 4000; ++i) {
    const double a = 2 * 3.141592653589793 * i / 4000.0;
    const Vec2 p = 0.025 * Vec2(std::cos(a), std::sin(a));
    const Location loc = locate(m, p, hint);
    ASSERT_TRUE(loc.inside);
    if (hint != kNoTriangle && loc.path != LookupPath::kWalk) ++grid_uses;
    if (hint != kNoTriangle) max_steps = std::max<int>(max_steps, loc.walk_steps);
    hint = loc.triangle;
  }
  EXPECT_EQ(grid_uses, 0);
  EXPECT_LE(max_steps, 3);
}

TEST_P(ActiveTriangle, FindsTheTriangleAfterLongJumps) {
  const CanonicalMesh m = mesh();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.035, 0.035);
  TriangleIndex hint = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec2 p(u(rng), u(rng));  // anywhere: jumps across the whole patch
    const Location loc = locate(m, p, hint);
    const Location ref = locate_brute_force(m, p);
    expect_same(loc, ref, p);
    ASSERT_TRUE(loc.inside);
    hint = loc.triangle;
  }
}

TEST_P(ActiveTriangle, OutsidePointsAreReportedAndClampedToTheNearestBoundaryPoint) {
  const CanonicalMesh m = mesh();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ang(0, 2 * 3.141592653589793);
  for (int i = 0; i < 500; ++i) {
    const double a = ang(rng);
    const Vec2 p = 0.09 * Vec2(std::cos(a), std::sin(a));  // beyond the patch
    const Location loc = locate(m, p, 0);
    ASSERT_FALSE(loc.inside);
    ASSERT_EQ(loc.path, LookupPath::kClamped);
    ASSERT_NE(loc.triangle, kNoTriangle);
    // The clamp is no farther than any boundary vertex.
    const double d = (loc.point - p).norm();
    for (std::uint32_t e = 0; e < m.index->boundary_count; ++e) {
      const auto& be = m.index->boundary[e];
      const Vec2& q = m.uv[m.topology->triangles[be.triangle][(be.opposite + 1u) % 3u]];
      ASSERT_LE(d, (q - p).norm() + 1e-15);
    }
    // And it lies on the located triangle.
    const Triangle& tri = m.topology->triangles[static_cast<std::size_t>(loc.triangle)];
    const Vec2 back = loc.bary[0] * m.uv[tri[0]] + loc.bary[1] * m.uv[tri[1]] + loc.bary[2] * m.uv[tri[2]];
    ASSERT_LT((back - loc.point).norm(), 1e-15);
  }
}

TEST_P(ActiveTriangle, NonFinitePointsFindNoTriangle) {
  const Location loc = locate(mesh(), Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0), 0);
  EXPECT_EQ(loc.triangle, kNoTriangle);
  EXPECT_FALSE(loc.inside);
}

INSTANTIATE_TEST_SUITE_P(BothCanonicalSpaces, ActiveTriangle,
                         ::testing::Values(Space::kScs, Space::kDcs));

TEST(Barycentric, MatchesEquationSix) {
  const Vec2 a(0.01, 0.0), b(0.0, 0.02), c(-0.01, -0.005);
  const Vec2 p(0.001, 0.003);
  const Vec3 bary = barycentric(a, b, c, p);
  EXPECT_NEAR((bary[0] * a + bary[1] * b + bary[2] * c - p).norm(), 0.0, 1e-17);
  EXPECT_DOUBLE_EQ(bary.sum(), 1.0);
  EXPECT_EQ(barycentric(a, b, c, a), Vec3(1, 0, 0));
}

}  // namespace
}  // namespace imp::geo
