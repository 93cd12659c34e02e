#include "shared/geometry/surface_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "tests/support/patch_fixtures.hpp"

namespace imp::geo {
namespace {

constexpr double kPi = std::numbers::pi;

class SurfaceMap : public ::testing::Test {
 protected:
  void SetUp() override {
    f_ = test::make_grid_patch(30, 26, 0.07, 0.25, 3);
    v_ = f_->view();
  }
  // A random point strictly inside a random triangle, with its location.
  Vec2 random_inside(Space s, std::mt19937& rng, TriangleIndex* k_out = nullptr) {
    std::uniform_int_distribution<std::uint32_t> tri(0, f_->topology.triangle_count - 1);
    std::uniform_real_distribution<double> u(0.02, 0.98);
    const auto k = static_cast<TriangleIndex>(tri(rng));
    double b1 = u(rng), b2 = u(rng);
    if (b1 + b2 > 0.98) {
      b1 = 0.98 - b1;
      b2 = 0.98 - b2;
    }
    if (k_out) *k_out = k;
    return canonical_point(v_, s, k, Vec3(b1, b2, 1 - b1 - b2).cwiseMax(0.0));
  }
  std::unique_ptr<test::PatchFixture> f_;
  PatchView v_;
};

TEST_F(SurfaceMap, PsiInverseOfPsiIsTheIdentity) {
  std::mt19937 rng(1);
  double worst = 0;
  for (int i = 0; i < 20'000; ++i) {
    const Vec2 p = random_inside(Space::kDcs, rng);
    const SurfacePoint r = map_to_surface(v_, Space::kDcs, p, kNoTriangle);  // ψ
    ASSERT_TRUE(r.location.inside);
    double dist = 1.0;
    const Vec2 back = map_to_canonical(v_, Space::kDcs, r.location.triangle, r.position, &dist);
    worst = std::max(worst, (back - p).norm() / std::max(p.norm(), 0.07));
    ASSERT_LT(std::abs(dist), 1e-14);
  }
  EXPECT_LE(worst, 1e-12);
}

TEST_F(SurfaceMap, ZetaOfZetaInverseIsTheIdentity) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0.01, 0.99);
  double worst = 0;
  for (int i = 0; i < 20'000; ++i) {
    TriangleIndex k;
    random_inside(Space::kScs, rng, &k);
    double b1 = u(rng), b2 = u(rng);
    if (b1 + b2 > 1) {
      b1 = 1 - b1;
      b2 = 1 - b2;
    }
    const Vec3 r = surface_position(v_, k, Vec3(b1, b2, 1 - b1 - b2));
    const Vec2 uv = map_to_canonical(v_, Space::kScs, k, r);      // ζ⁻¹
    const SurfacePoint back = map_to_surface(v_, Space::kScs, uv, k);  // ζ
    worst = std::max(worst, (back.position - r).norm() / r.norm());
  }
  EXPECT_LE(worst, 1e-12);
}

TEST_F(SurfaceMap, EtaInverseOfEtaIsTheIdentity) {
  std::mt19937 rng(3);
  double worst = 0;
  TriangleIndex hint = kNoTriangle;
  for (int i = 0; i < 20'000; ++i) {
    const Vec2 p = random_inside(Space::kScs, rng);
    Location loc;
    const Vec2 q = map_between(v_, Space::kScs, p, hint, &loc);  // η
    hint = loc.triangle;
    const Vec2 back = map_between(v_, Space::kDcs, q, kNoTriangle);  // η⁻¹
    worst = std::max(worst, (back - p).norm() / std::max(p.norm(), 0.07));
  }
  EXPECT_LE(worst, 1e-12);
}

TEST_F(SurfaceMap, BarycentricFormEqualsEquationSeven) {
  std::mt19937 rng(4);
  for (int i = 0; i < 1000; ++i) {
    const Vec2 p = random_inside(Space::kDcs, rng);
    const Location loc = locate(v_.canonical(Space::kDcs), p, kNoTriangle);
    const Triangle& t = v_.triangle(loc.triangle);
    const auto& u = f_->state.uv_dcs;
    const auto& x = f_->state.position;
    Eigen::Matrix2d T_dc;
    T_dc << u[t[0]] - u[t[2]], u[t[1]] - u[t[2]];
    Eigen::Matrix<double, 3, 2> T_p;
    T_p << x[t[0]] - x[t[2]], x[t[1]] - x[t[2]];
    const Vec3 r7 = T_p * T_dc.inverse() * (p - u[t[2]]) + x[t[2]];  // eq. (7)
    ASSERT_LT((r7 - surface_position(v_, loc.triangle, loc.bary)).norm(), 1e-14);
  }
}

TEST_F(SurfaceMap, PositionAndShadedNormalAreContinuousAcrossEverySharedEdge) {
  double worst_p = 0, worst_n = 0;
  const double fractions[] = {0.0, 0.1, 0.37, 0.5, 0.81, 1.0};
  for (std::uint32_t k = 0; k < f_->topology.triangle_count; ++k) {
    for (int i = 0; i < 3; ++i) {
      const TriangleIndex m = f_->index.neighbor[k][static_cast<std::size_t>(i)];
      if (m == kNoTriangle) continue;
      const Triangle& tk = f_->topology.triangles[k];
      const Triangle& tm = f_->topology.triangles[static_cast<std::size_t>(m)];
      const Vec2& a = f_->state.uv_dcs[tk[static_cast<std::size_t>((i + 1) % 3)]];
      const Vec2& b = f_->state.uv_dcs[tk[static_cast<std::size_t>((i + 2) % 3)]];
      for (double s : fractions) {
        const Vec2 p = s * a + (1 - s) * b;
        // Barycentrics of the edge point computed in each triangle, as the lookup does.
        const Vec3 bk = barycentric(f_->state.uv_dcs[tk[0]], f_->state.uv_dcs[tk[1]],
                                    f_->state.uv_dcs[tk[2]], p).cwiseMax(0.0);
        const Vec3 bm = barycentric(f_->state.uv_dcs[tm[0]], f_->state.uv_dcs[tm[1]],
                                    f_->state.uv_dcs[tm[2]], p).cwiseMax(0.0);
        const auto k_idx = static_cast<TriangleIndex>(k);
        worst_p = std::max(worst_p, (surface_position(v_, k_idx, bk / bk.sum()) -
                                     surface_position(v_, m, bm / bm.sum())).norm());
        worst_n = std::max(worst_n, (shaded_normal(v_, k_idx, bk / bk.sum()) -
                                     shaded_normal(v_, m, bm / bm.sum())).norm());
        worst_p = std::max(worst_p, (curved_surface_position(v_, k_idx, bk / bk.sum()) -
                                     curved_surface_position(v_, m, bm / bm.sum())).norm());
      }
    }
  }
  EXPECT_LE(worst_p, 1e-12);
  EXPECT_LE(worst_n, 1e-12);
}

TEST_F(SurfaceMap, EveryToolFrameIsOrthonormalAndRightHanded) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> spin(-kPi, kPi), off(-0.06, 0.04);
  for (int i = 0; i < 5000; ++i) {
    const Space s = (i % 2) ? Space::kScs : Space::kDcs;
    const TangentGroup g = (i % 3) ? TangentGroup::kAxisAligned : TangentGroup::kPrincipal;
    const Vec2 p = random_inside(s, rng);
    const Location loc = locate(v_.canonical(s), p, kNoTriangle);
    const double d = off(rng);
    const Pose pose = surface_pose(v_, s, loc, d, g, (i % 4) ? spin(rng) : 0.0);
    const Mat3& R = pose.rotation;
    ASSERT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12);
    ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
    const Vec3 n = shaded_normal(v_, loc.triangle, loc.bary);
    ASSERT_LT((R.col(2) + n).norm(), 1e-12);  // tool z = −n
    ASSERT_LT((pose.position - surface_position(v_, loc.triangle, loc.bary) - d * n).norm(), 1e-15);
  }
}

TEST_F(SurfaceMap, AxisAlignedTangentFollowsTheCanonicalXAxis) {
  // Through the triangle's Jacobian, moving along +x in the canonical space moves the physical
  // point along the Group A tangent.
  std::mt19937 rng(8);
  for (int i = 0; i < 500; ++i) {
    const Vec2 p = random_inside(Space::kScs, rng);
    const Location loc = locate(v_.canonical(Space::kScs), p, kNoTriangle);
    const double h = 1e-7;
    const Vec2 q = p + Vec2(h, 0);
    const Vec3 bq = barycentric(v_.topology->uv_scs[v_.triangle(loc.triangle)[0]],
                                v_.topology->uv_scs[v_.triangle(loc.triangle)[1]],
                                v_.topology->uv_scs[v_.triangle(loc.triangle)[2]], q);
    const Vec3 dr = (surface_position(v_, loc.triangle, bq) -
                     surface_position(v_, loc.triangle, loc.bary)) / h;
    const Vec3 t = physical_tangent(v_, Space::kScs, loc.triangle, TangentGroup::kAxisAligned);
    ASSERT_LT((dr - t).norm(), 1e-6 * t.norm());
  }
}

TEST_F(SurfaceMap, ToolRotationHandlesATangentParallelToTheNormal) {
  const Vec3 n = Vec3(0.2, -0.1, 1.0).normalized();
  const Mat3 R = tool_rotation(n, 3.0 * n, 0.0);
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  EXPECT_LT((R.col(2) + n).norm(), 1e-15);
  // Spin rotates the tangent about the tool axis.
  const Mat3 R0 = tool_rotation(n, Vec3::UnitX(), 0.0);
  const Mat3 R1 = tool_rotation(n, Vec3::UnitX(), 0.3);
  EXPECT_NEAR(std::acos(R0.col(0).dot(R1.col(0))), 0.3, 1e-12);
  EXPECT_LT((R0.col(2) - R1.col(2)).norm(), 1e-15);
}

TEST(SphereCap, CanonicalCircleMapsToGeodesicCircleWithinTheDiscretisationError) {
  const double R = 0.10, s = 0.025;
  const Vec3 c(0.26, 0.025, 0.08);
  double h = 0;
  auto cap = test::make_sphere_cap_patch(R, 0.03, 0.002, c, &h);
  const PatchView v = cap->view();
  // The mesh point is the linear interpolation of the exponential map over a triangle of edge ≤ h.
  // For a map whose second derivative is bounded by ~1/R (the sphere's curvature; here ρ/R ≤ 0.3),
  // the interpolation error is ≤ h²/(8R)·(a few): bound it by h²/R (0.04 mm at h = 2 mm).
  const double bound = h * h / R;
  double worst = 0;
  TriangleIndex hint = kNoTriangle;
  for (int i = 0; i < 3600; ++i) {
    const double a = 2 * kPi * i / 3600.0;
    const SurfacePoint sp = map_to_surface(v, Space::kDcs, s * Vec2(std::cos(a), std::sin(a)), hint);
    ASSERT_TRUE(sp.location.inside);
    hint = sp.location.triangle;
    const Vec3 d = (sp.position - c).normalized();
    const double geodesic = R * std::acos(std::clamp(d.z(), -1.0, 1.0));
    worst = std::max(worst, std::abs(geodesic - s));
    // And the azimuth is preserved (the log map's angle is the sphere's azimuth).
    const double phi = std::atan2(d.y(), d.x());
    ASSERT_LT(std::abs(std::remainder(phi - a, 2 * kPi)) * R * std::sin(s / R), bound);
  }
  std::printf("sphere cap: worst geodesic error %.3g m, bound h^2/R = %.3g m, max edge %.3g m\n",
              worst, bound, h);
  EXPECT_LE(worst, bound) << "max edge " << h;
  EXPECT_GT(worst, 0.0);  // the mesh is not the sphere: a zero error would mean a broken test
}

// The Phong-curved point against the exact sphere: the flat triangle's sagitta (of order h²/8R)
// drops to fourth order, the vertices stay where they are, and its rate is its derivative.
TEST(SphereCap, TheCurvedSurfaceRemovesTheSagitta) {
  const double R = 0.10;
  const Vec3 c(0.26, 0.025, 0.08);
  double h = 0;
  auto cap = test::make_sphere_cap_patch(R, 0.045, 0.012, c, &h);  // coarse: 12 mm edges
  const PatchView v = cap->view();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double flat_worst = 0, curved_worst = 0, flat_mean = 0, curved_mean = 0, rate_worst = 0;
  int n = 0;
  for (std::uint32_t k = 0; k < cap->topology.triangle_count; ++k) {
    const auto kk = static_cast<TriangleIndex>(k);
    for (int i = 0; i < 3; ++i) {  // the vertices are interpolated exactly
      Vec3 corner = Vec3::Zero();
      corner[i] = 1.0;
      EXPECT_LE((curved_surface_position(v, kk, corner) -
                 cap->state.position[cap->topology.triangles[k][static_cast<std::size_t>(i)]])
                    .norm(),
                1e-15);
    }
    for (int j = 0; j < 20; ++j, ++n) {
      double b1 = u(rng), b2 = u(rng);
      if (b1 + b2 > 1) {
        b1 = 1 - b1;
        b2 = 1 - b2;
      }
      const Vec3 b(b1, b2, 1 - b1 - b2);
      const double flat = (surface_position(v, kk, b) - c).norm() - R;
      const double curved = (curved_surface_position(v, kk, b) - c).norm() - R;
      flat_worst = std::max(flat_worst, std::abs(flat));
      curved_worst = std::max(curved_worst, std::abs(curved));
      flat_mean += flat;
      curved_mean += curved;
      // The rate against a central difference along a random barycentric direction.
      const Vec3 db(u(rng) - 0.5, u(rng) - 0.5, 0.0);
      const Vec3 rate(db[0], db[1], -db[0] - db[1]);
      const double e = 1e-6;
      const Vec3 fd = (curved_surface_position(v, kk, b + e * rate) -
                       curved_surface_position(v, kk, b - e * rate)) / (2 * e);
      rate_worst = std::max(rate_worst, (curved_surface_rate(v, kk, b, rate) - fd).norm() /
                                            (fd.norm() + 1e-12));
    }
  }
  flat_mean /= n;
  curved_mean /= n;
  std::printf("12 mm edges on R = 10 cm: flat radius error worst %.3g m mean %.3g m; curved worst "
              "%.3g m mean %.3g m\n", flat_worst, flat_mean, curved_worst, curved_mean);
  EXPECT_LT(flat_mean, -h * h / (20 * R)) << "the flat triangles lie inside the sphere";
  EXPECT_LT(curved_worst, flat_worst / 20);
  EXPECT_LT(std::abs(curved_mean), std::abs(flat_mean) / 20);
  EXPECT_LT(rate_worst, 1e-6);
}

}  // namespace
}  // namespace imp::geo
