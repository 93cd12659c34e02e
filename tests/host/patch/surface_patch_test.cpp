// The surface patch: selection (seed, constant cardinality, SCS against the exact sphere log
// map), Group A/B reference tangents, per-frame DCS that does not spin, and the rejections.
#include "host/patch/surface_patch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "host/surface/sphere_cap.hpp"
#include "host/surface/vertex_normals.hpp"

namespace imp::host {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;
const Vec3 kCentre(0.26, 0.025, 0.08);

struct Surface {
  TriangleMesh mesh;
  std::vector<Vec3> normals;
};

/// A sphere cap standing in for the tracked balloon surface (exact normals).
Surface balloon(double radius_m = 0.10, double cap_m = 0.06, double edge_m = 0.0025) {
  Surface s;
  s.mesh = make_sphere_cap({kCentre, radius_m, cap_m, edge_m});
  for (const auto& p : s.mesh.vertices) s.normals.push_back((p - kCentre).normalized());
  return s;
}

/// A planar grid bent onto a cylinder of radius `r` whose axis is parallel to base x through
/// kCentre: k_max = 1/r across (base y at the top), k_min = 0 along x.
Surface cylinder(double r, double half_m, double h) {
  Surface s;
  const int n = static_cast<int>(std::round(2.0 * half_m / h)) + 1;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = -half_m + i * h;
      const double y = -half_m + j * h + (i % 2) * 0.3 * h;  // not axis-aligned rows
      const double a = y / r;
      s.mesh.vertices.push_back(kCentre + Vec3(x, r * std::sin(a), r * std::cos(a)));
      s.normals.emplace_back(0.0, std::sin(a), std::cos(a));
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      s.mesh.triangles.push_back({a, a + 1, a + n + 1});
      s.mesh.triangles.push_back({a, a + n + 1, a + n});
    }
  }
  return s;
}

PatchConfig config(double radius_m = 0.03) {
  PatchConfig c;
  c.seed_point_m = {kCentre.x(), kCentre.y(), kCentre.z() + 0.10};
  c.radius_m = radius_m;
  return c;
}

Vec2 exact_log(const Vec3& p, double r) {
  const Vec3 d = (p - kCentre).normalized();
  const double theta = std::acos(std::clamp(d.z(), -1.0, 1.0));
  const double phi = std::atan2(d.y(), d.x());
  return r * theta * Vec2(std::cos(phi), std::sin(phi));
}

TEST(SurfacePatch, SelectsTheTrianglesWithinTheGeodesicRadiusAroundTheSeed) {
  const Surface s = balloon();
  const SurfacePatch patch(s.mesh, s.normals, config(0.03), 42);
  const auto& t = patch.topology();
  EXPECT_EQ(t.session_id, 42U);
  EXPECT_EQ(t.seed_vertex, 0U);
  EXPECT_EQ(patch.seed_surface_vertex(), 0);  // the pole is vertex 0 of the cap
  EXPECT_EQ(t.vertex_count, patch.vertex_count());
  EXPECT_EQ(t.triangle_count, patch.triangle_count());
  EXPECT_EQ(patch.surface_vertex_count(), s.mesh.vertices.size());
  // The patch covers the disc of 3 cm: every surface vertex within it is in, and the triangles
  // reaching into it reach at most an edge (2.5 mm, 3.5 mm on the diagonals) beyond it.
  std::vector<std::uint8_t> in(s.mesh.vertices.size(), 0);
  for (const auto v : patch.surface_vertex()) in[static_cast<std::size_t>(v)] = 1;
  for (std::size_t v = 0; v < s.mesh.vertices.size(); ++v) {
    const double d = exact_log(s.mesh.vertices[v], 0.10).norm();
    if (d <= 0.0299) {
      EXPECT_TRUE(in[v]) << "vertex " << v << " at " << d;
    }
    if (d > 0.0301 + 0.0036) {
      EXPECT_FALSE(in[v]) << "vertex " << v << " at " << d;
    }
  }
  // Every point of the disc's rim lies in a patch triangle of the SCS.
  int uncovered = 0;
  for (int k = 0; k < 720; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 720.0;
    const Vec2 q = 0.0299 * Vec2(std::cos(a), std::sin(a));
    bool covered = false;
    for (std::uint32_t i = 0; i < t.triangle_count && !covered; ++i) {
      const Vec2& p0 = t.uv_scs[t.triangles[i][0]];
      const Vec2& p1 = t.uv_scs[t.triangles[i][1]];
      const Vec2& p2 = t.uv_scs[t.triangles[i][2]];
      const auto cross = [](const Vec2& x, const Vec2& y) { return x.x() * y.y() - x.y() * y.x(); };
      covered = cross(p1 - p0, q - p0) >= 0.0 && cross(p2 - p1, q - p1) >= 0.0 &&
                cross(p0 - p2, q - p2) >= 0.0;  // counter-clockwise in the SCS
    }
    if (!covered) ++uncovered;
  }
  EXPECT_EQ(uncovered, 0) << "of 720 points at 2.99 cm";
  // SCS = the DEM: within 0.1 mm of the exact log map with u = base x.
  double worst = 0.0;
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
    const Vec3& p = s.mesh.vertices[static_cast<std::size_t>(patch.surface_vertex()[v])];
    worst = std::max(worst, (t.uv_scs[v] - exact_log(p, 0.10)).norm());
  }
  EXPECT_LE(worst, 1e-4);
  EXPECT_NEAR(patch.scs_seed_axis().dot(Vec3::UnitX()), 1.0, 1e-12);
  EXPECT_TRUE(geo::validate_topology(t).ok());
}

TEST(SurfacePatch, ARadiusBelowAnEdgeGivesTheSeedsFan) {
  const Surface s = balloon();
  const SurfacePatch patch(s.mesh, s.normals, config(0.0001), 1);
  std::size_t fan = 0;
  for (const auto& tri : s.mesh.triangles) {
    if (tri[0] == 0 || tri[1] == 0 || tri[2] == 0) ++fan;
  }
  ASSERT_GT(fan, 2U);
  EXPECT_EQ(patch.topology().triangle_count, fan);
  EXPECT_EQ(patch.topology().vertex_count, fan + 1);  // an inner vertex's fan is a disc
}

TEST(SurfacePatch, KeepsItsCardinalityWhileTheSurfaceDeforms) {
  const Surface s0 = balloon(0.10);
  SurfacePatch patch(s0.mesh, s0.normals, config(0.03), 1);
  const std::uint32_t nv = patch.topology().vertex_count;
  const std::uint32_t nt = patch.topology().triangle_count;
  auto state = std::make_unique<geo::PatchState>();
  for (const double r : {0.10, 0.105, 0.11, 0.102}) {
    // The balloon inflates about its centre: same vertices, same triangles, R changes.
    std::vector<Vec3> p;
    for (const auto& x : s0.mesh.vertices) p.push_back(kCentre + (x - kCentre) * (r / 0.10));
    const PatchUpdate u = patch.update(p, s0.normals, *state);
    ASSERT_TRUE(u.ok()) << to_string(u.status);
    EXPECT_EQ(state->vertex_count, nv);
    EXPECT_EQ(patch.topology().vertex_count, nv);
    EXPECT_EQ(patch.topology().triangle_count, nt);
    // The DCS grows with the sphere: geodesic distances scale with R.
    double worst = 0.0;
    for (std::uint32_t v = 0; v < nv; ++v) {
      worst = std::max(worst, (state->uv_dcs[v] - patch.topology().uv_scs[v] * (r / 0.10)).norm());
      EXPECT_EQ(state->position[v], p[static_cast<std::size_t>(patch.surface_vertex()[v])]);
    }
    // Not to rounding: the cap is symmetric, so vertices tie in the DEM's freeze order, and the
    // scaling's rounding can flip a tie, which changes what the later vertex averages over.
    EXPECT_LE(worst, 1e-4) << "R = " << r;
  }
}

TEST(SurfacePatch, GroupBFallsBackToGroupAOnTheUmbilicSphere) {
  const Surface s = balloon();
  const SurfacePatch patch(s.mesh, s.normals, config(0.03), 1);
  EXPECT_EQ(patch.umbilic_count(), patch.triangle_count());
  for (std::uint32_t k = 0; k < patch.topology().triangle_count; ++k) {
    EXPECT_EQ(patch.topology().principal_tangent_scs[k], Vec2(1.0, 0.0));
    const FaceCurvature& c = patch.selection_curvature()[k];
    EXPECT_NEAR(c.k_max, 10.0, 1.0);  // 1/R
    EXPECT_NEAR(c.k_min, 10.0, 1.0);
  }
}

TEST(SurfacePatch, GroupBFollowsThePrincipalDirectionOnACylinder) {
  // k_max = 1/5 cm across the cylinder (base y at the seed), SCS u axis = base x: the Group B
  // tangent is ±v in SCS, with one sign over the whole patch.
  const Surface s = cylinder(0.05, 0.04, 0.002);
  PatchConfig c = config(0.02);
  c.seed_point_m = {kCentre.x(), kCentre.y(), kCentre.z() + 0.05};
  const SurfacePatch patch(s.mesh, s.normals, c, 1);
  const auto& t = patch.topology();
  ASSERT_GT(t.triangle_count, 100U);
  EXPECT_EQ(patch.umbilic_count(), 0U);
  double worst = 0.0;
  const Vec2 first = t.principal_tangent_scs[0];
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    const Vec2 d = t.principal_tangent_scs[k];
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    worst = std::max(worst, std::acos(std::min(1.0, std::abs(d.y()))));
    EXPECT_GT(d.dot(first), 0.0) << "triangle " << k << ": sign not consistent";
    EXPECT_NEAR(patch.selection_curvature()[k].k_max, 20.0, 2.0);
    EXPECT_NEAR(patch.selection_curvature()[k].k_min, 0.0, 2.0);
  }
  // In SCS the circumferential direction is v exactly along the meridian through the seed and
  // within a few degrees elsewhere (the DEM's flattening of the cylinder is an isometry).
  EXPECT_LE(worst, 3.0 * kDeg);
}

TEST(SurfacePatch, TheDcsDoesNotSpinOverASixtySecondNoisyBreathingRun) {
  // 60 s at 30 Hz: R(t) between 10 and 11 cm at 0.5 Hz, the whole object wobbling ±3° about a
  // horizontal axis that turns slowly (a coning normal: the case that makes a projected seed
  // axis drift), vertex noise σ = 0.05 mm — 2 % of the 2.5 mm edges, as 0.5 mm tracking noise is
  // on the FEM surface's ~2 cm edges — and normals recomputed from the noisy mesh.
  // (IMP_TEST_SIGMA=<m> overrides σ for exploration: 0.1 mm gives about 0.12°, 0 gives 0.016°.)
  const Surface s0 = balloon(0.10, 0.045, 0.0025);
  std::vector<Vec3> n0(s0.mesh.vertices.size());
  compute_vertex_normals(s0.mesh, n0);
  SurfacePatch patch(s0.mesh, n0, config(0.03), 1);
  auto state = std::make_unique<geo::PatchState>();
  std::mt19937_64 rng(5);
  const char* sigma_env = std::getenv("IMP_TEST_SIGMA");
  std::normal_distribution<double> noise(0.0, sigma_env ? std::atof(sigma_env) : 0.00005);
  std::vector<Vec3> p(s0.mesh.vertices.size());
  std::vector<Vec3> n(p.size());
  double worst = 0.0;
  double worst_dem = 0.0;
  for (int k = 1; k <= 1800; ++k) {
    const double t = k / 30.0;
    const double r = 0.10 + 0.01 * (1.0 - std::cos(2.0 * std::numbers::pi * 0.5 * t)) / 2.0;
    const double tilt = 3.0 * kDeg * std::sin(2.0 * std::numbers::pi * 0.5 * t);
    const double heading = 2.0 * std::numbers::pi * 0.05 * t;
    const Eigen::Matrix3d rot =
        Eigen::AngleAxisd(tilt, Vec3(std::cos(heading), std::sin(heading), 0.0)).toRotationMatrix();
    for (std::size_t v = 0; v < p.size(); ++v) {
      p[v] = kCentre + rot * ((s0.mesh.vertices[v] - kCentre) * (r / 0.10)) +
             Vec3(noise(rng), noise(rng), noise(rng));
    }
    compute_vertex_normals(p, s0.mesh.triangles, n);
    const PatchUpdate u = patch.update(p, n, *state);
    ASSERT_TRUE(u.ok()) << "frame " << k << ": " << to_string(u.status);
    worst = std::max(worst, std::abs(dcs_rotation_rad(patch.topology(), *state)));
    // The DCS of the noisy mesh against the exact log map of the noise-free sphere of radius R,
    // in the object's frame: the DEM's error on a tracked-quality surface.
    if (k % 60 == 0) {
      for (std::uint32_t v = 0; v < state->vertex_count; ++v) {
        const Vec3 clean = s0.mesh.vertices[static_cast<std::size_t>(patch.surface_vertex()[v])];
        const Vec3 at_r = kCentre + (clean - kCentre) * (r / 0.10);
        worst_dem = std::max(worst_dem, (state->uv_dcs[v] - exact_log(at_r, r)).norm());
      }
    }
  }
  std::printf("DCS orientation vs SCS over 60 s: max %.4f deg; DEM error on the noisy mesh: "
              "max %.3f mm\n", worst / kDeg, worst_dem * 1e3);
  EXPECT_LE(worst, 0.1 * kDeg);
  EXPECT_LE(worst_dem, 0.5e-3);
}

TEST(SurfacePatch, DcsRotationIsTheTurnOfTheMapAboutTheSeedWhateverItsScale) {
  const Surface s = balloon(0.10, 0.04, 0.0025);
  SurfacePatch patch(s.mesh, s.normals, config(0.03), 1);
  auto state = std::make_unique<geo::PatchState>();
  ASSERT_TRUE(patch.update(s.mesh.vertices, s.normals, *state).ok());
  EXPECT_NEAR(dcs_rotation_rad(patch.topology(), *state), 0.0, 1e-9);
  // The DCS turned by a known angle and scaled (a breathing object's map).
  for (const double angle : {0.3, -1.2, 3.0}) {
    auto turned = std::make_unique<geo::PatchState>(*state);
    const Eigen::Rotation2Dd rot(angle);
    for (std::uint32_t v = 0; v < turned->vertex_count; ++v)
      turned->uv_dcs[v] = 1.1 * (rot * state->uv_dcs[v]);
    EXPECT_NEAR(dcs_rotation_rad(patch.topology(), *turned), angle, 1e-9);
  }
  auto other = std::make_unique<geo::PatchState>(*state);
  other->vertex_count -= 1;
  EXPECT_EQ(dcs_rotation_rad(patch.topology(), *other), 0.0);
}

TEST(SurfacePatch, SelectionRejectsBadConfigurationsAndSurfaces) {
  const Surface s = balloon(0.10, 0.04, 0.0025);
  PatchConfig c = config(0.03);
  const auto message = [&](const TriangleMesh& m, std::span<const Vec3> n, const PatchConfig& cc) {
    try {
      const SurfacePatch p(m, n, cc, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  c.seed_vertex = static_cast<std::int64_t>(s.mesh.vertices.size());
  EXPECT_NE(message(s.mesh, s.normals, c).find("seed_vertex"), std::string::npos);
  c.seed_vertex = 0;
  c.radius_m = 0.03;
  c.reference_direction = {0.0, 0.0, 1.0};  // along the seed normal
  EXPECT_NE(message(s.mesh, s.normals, c).find("reference_direction"), std::string::npos);
  c.reference_direction = {1.0, 0.0, 0.0};
  const std::vector<Vec3> few(3, Vec3::UnitZ());
  EXPECT_NE(message(s.mesh, few, c).find("normals"), std::string::npos);
  std::vector<Vec3> bad = s.normals;
  bad[5] *= 2.0;
  EXPECT_NE(message(s.mesh, bad, c).find("surface vertex 5"), std::string::npos);
  TriangleMesh flipped = s.mesh;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  EXPECT_NE(message(flipped, s.normals, c).find("unusable"), std::string::npos);
  // Over the capacity of protocol/capacities.hpp.
  const Surface fine = balloon(0.10, 0.07, 0.001);
  PatchConfig big = config(0.07);
  EXPECT_NE(message(fine.mesh, fine.normals, big).find("capacity"), std::string::npos);
}

TEST(SurfacePatch, UpdateReportsBadFramesWithoutThrowing) {
  const Surface s = balloon(0.10, 0.04, 0.0025);
  SurfacePatch patch(s.mesh, s.normals, config(0.03), 1);
  auto state = std::make_unique<geo::PatchState>();
  std::vector<Vec3> p = s.mesh.vertices;
  std::vector<Vec3> n = s.normals;
  EXPECT_EQ(patch.update(std::span<const Vec3>(p).first(p.size() - 1), n, *state).status,
            PatchStatus::kSizeMismatch);
  const auto pv = static_cast<std::size_t>(patch.surface_vertex()[7]);
  n[pv] = Vec3(std::nan(""), 0, 0);
  PatchUpdate u = patch.update(p, n, *state);
  EXPECT_EQ(u.status, PatchStatus::kBadNormal);
  EXPECT_EQ(u.element, 7U);
  n[pv] = s.normals[pv];
  p[pv].x() = std::numeric_limits<double>::infinity();
  u = patch.update(p, n, *state);
  EXPECT_FALSE(u.ok());
  p[pv] = s.mesh.vertices[pv];
  // A vertex moved across its neighbours (several edges sideways) folds the DCS.
  p[pv] += 0.008 * (p[pv] - p[static_cast<std::size_t>(patch.seed_surface_vertex())]).normalized();
  u = patch.update(p, n, *state);
  EXPECT_FALSE(u.ok()) << "a folded patch must be reported";
  p[pv] = s.mesh.vertices[pv];
  EXPECT_TRUE(patch.update(p, n, *state).ok());
  // Visible fraction over the patch.
  std::vector<std::uint8_t> vis(s.mesh.vertices.size(), 0);
  EXPECT_DOUBLE_EQ(patch.visible_fraction(vis), 0.0);
  for (const auto v : patch.surface_vertex()) vis[static_cast<std::size_t>(v)] = 1;
  EXPECT_DOUBLE_EQ(patch.visible_fraction(vis), 1.0);
  EXPECT_DOUBLE_EQ(patch.visible_fraction(std::span<const std::uint8_t>(vis).first(3)), 0.0);
}

}  // namespace
}  // namespace imp::host
