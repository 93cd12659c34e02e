// The Discrete Exponential Map against the exact log map of a sphere, its orientation, its
// input checks and the seed-axis carrier.
#include "host/dem/discrete_exponential_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "host/dem/mesh_adjacency.hpp"
#include "host/dem/seed_frame.hpp"
#include "host/surface/sphere_cap.hpp"

namespace imp::dem {
namespace {

constexpr double kR = 0.10;
const Vec3 kCentre(0.26, 0.025, 0.08);

struct Cap {
  host::TriangleMesh mesh;
  std::vector<Vec3> normals;
  MeshAdjacency adjacency;
};

Cap make_cap(double cap_radius_m, double edge_m) {
  Cap c;
  c.mesh = host::make_sphere_cap({kCentre, kR, cap_radius_m, edge_m});
  for (const auto& p : c.mesh.vertices) c.normals.push_back((p - kCentre).normalized());
  c.adjacency = MeshAdjacency(c.mesh.vertices.size(), c.mesh.triangles);
  return c;
}

/// The exact log map of the sphere at its pole, u axis = base x, v axis = base y.
Vec2 exact_log(const Vec3& p) {
  const Vec3 d = (p - kCentre).normalized();
  const double theta = std::acos(std::clamp(d.z(), -1.0, 1.0));
  const double phi = std::atan2(d.y(), d.x());
  return kR * theta * Vec2(std::cos(phi), std::sin(phi));
}

double max_error(const Cap& c, const DemWorkspace& ws, std::size_t* reached = nullptr) {
  double worst = 0.0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < c.mesh.vertices.size(); ++v) {
    if (!ws.reached(v)) continue;
    ++count;
    worst = std::max(worst, (ws.uv()[v] - exact_log(c.mesh.vertices[v])).norm());
  }
  if (reached != nullptr) *reached = count;
  return worst;
}

TEST(DiscreteExponentialMap, MatchesTheSphereLogMapWithinATenthOfAMillimetre) {
  // R = 10 cm, geodesic radius 3 cm, a clean mesh at three resolutions (2 mm is the tracked
  // surface's scale, 1 mm the finest the capacities allow at this radius).
  for (const double edge : {0.003, 0.002, 0.001}) {
    const Cap c = make_cap(0.03, edge);
    DemWorkspace ws(c.mesh.vertices.size());
    ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()}, 0.0301, ws),
              DemStatus::kOk);
    std::size_t reached = 0;
    const double err = max_error(c, ws, &reached);
    EXPECT_EQ(reached, c.mesh.vertices.size()) << "edge " << edge;
    EXPECT_LE(err, 1e-4) << "edge " << edge << " m";
    RecordProperty("max_error_um_edge_" + std::to_string(static_cast<int>(edge * 1e4)),
                   std::to_string(err * 1e6));
    std::printf("edge %.1f mm, %zu vertices: max |DEM - log| = %.2f um\n", edge * 1e3,
                c.mesh.vertices.size(), err * 1e6);
  }
}

TEST(DiscreteExponentialMap, SeedIsAtTheOriginAndItsAxisIsU) {
  const Cap c = make_cap(0.03, 0.002);
  DemWorkspace ws(c.mesh.vertices.size());
  // u axis along base y: the map is the exact one turned by −90°.
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3(0.0, 2.0, 0.3)},
                        std::numeric_limits<double>::infinity(), ws),
            DemStatus::kOk);
  EXPECT_EQ(ws.uv()[0], Vec2::Zero());
  EXPECT_EQ(ws.order()[0], 0);
  const Eigen::Rotation2Dd turn(-std::numbers::pi / 2.0);
  double worst = 0.0;
  for (std::size_t v = 0; v < c.mesh.vertices.size(); ++v) {
    worst = std::max(worst, (ws.uv()[v] - turn * exact_log(c.mesh.vertices[v])).norm());
  }
  EXPECT_LE(worst, 1e-4);
  EXPECT_NEAR(ws.frame_u(0).dot(Vec3::UnitY()), 1.0, 1e-12);
  EXPECT_NEAR(ws.frame_v(0).dot(-Vec3::UnitX()), 1.0, 1e-12);
}

TEST(DiscreteExponentialMap, KeepsTheOrientationOfEveryTriangle) {
  const Cap c = make_cap(0.03, 0.002);
  DemWorkspace ws(c.mesh.vertices.size());
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()},
                        std::numeric_limits<double>::infinity(), ws),
            DemStatus::kOk);
  for (std::size_t t = 0; t < c.mesh.triangles.size(); ++t) {
    const auto& tri = c.mesh.triangles[t];
    const Vec2 a = ws.uv()[static_cast<std::size_t>(tri[1])] - ws.uv()[static_cast<std::size_t>(tri[0])];
    const Vec2 b = ws.uv()[static_cast<std::size_t>(tri[2])] - ws.uv()[static_cast<std::size_t>(tri[0])];
    ASSERT_GT(a.x() * b.y() - a.y() * b.x(), 0.0) << "triangle " << t;
  }
}

TEST(DiscreteExponentialMap, RadiusLimitsTheReachedVerticesAndOrderIsByDistance) {
  const Cap c = make_cap(0.03, 0.002);
  DemWorkspace ws(c.mesh.vertices.size());
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()}, 0.015, ws),
            DemStatus::kOk);
  EXPECT_LT(ws.reached_count(), c.mesh.vertices.size());
  EXPECT_GT(ws.reached_count(), 10U);
  double last = 0.0;
  for (const std::int32_t v : ws.order()) {
    const double d = ws.distance(static_cast<std::size_t>(v));
    EXPECT_LE(d, 0.015);
    EXPECT_GE(d, last - 1e-4);  // Dijkstra order up to the averaging's small non-monotonicity
    last = std::max(last, d);
  }
  for (std::size_t v = 0; v < c.mesh.vertices.size(); ++v) {
    const double exact = exact_log(c.mesh.vertices[v]).norm();
    if (exact < 0.0145) {
      EXPECT_TRUE(ws.reached(v)) << "vertex " << v << " at " << exact;
    }
    if (!ws.reached(v)) {
      EXPECT_TRUE(std::isnan(ws.uv()[v].x()));
      EXPECT_TRUE(std::isinf(ws.distance(v)));
    }
  }
}

TEST(DiscreteExponentialMap, AReusedWorkspaceGivesTheSameMap) {
  const Cap c = make_cap(0.03, 0.002);
  DemWorkspace ws(c.mesh.vertices.size());
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()}, 0.03, ws),
            DemStatus::kOk);
  const std::vector<Vec2> first(ws.uv().begin(), ws.uv().end());
  // A small call in between must leave nothing behind.
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {5, Vec3::UnitY()}, 0.004, ws),
            DemStatus::kOk);
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()}, 0.03, ws),
            DemStatus::kOk);
  for (std::size_t v = 0; v < first.size(); ++v) {
    if (std::isnan(first[v].x())) {
      EXPECT_TRUE(std::isnan(ws.uv()[v].x()));
    } else {
      EXPECT_EQ(ws.uv()[v], first[v]) << "vertex " << v;
    }
  }
}

TEST(DiscreteExponentialMap, IsInvariantToARigidMotionOfTheSurface) {
  const Cap c = make_cap(0.03, 0.002);
  DemWorkspace ws(c.mesh.vertices.size());
  ASSERT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()}, 0.03, ws),
            DemStatus::kOk);
  const std::vector<Vec2> base(ws.uv().begin(), ws.uv().end());
  const Eigen::Isometry3d T = Eigen::Translation3d(0.1, -0.2, 0.3) *
                              Eigen::AngleAxisd(0.7, Vec3(1.0, 2.0, -0.5).normalized());
  std::vector<Vec3> p;
  std::vector<Vec3> n;
  for (std::size_t v = 0; v < c.mesh.vertices.size(); ++v) {
    p.push_back(T * c.mesh.vertices[v]);
    n.push_back(T.linear() * c.normals[v]);
  }
  ASSERT_EQ(compute_dem(c.adjacency, p, n, {0, T.linear() * Vec3::UnitX()}, 0.03, ws),
            DemStatus::kOk);
  for (std::size_t v = 0; v < base.size(); ++v) {
    if (!std::isnan(base[v].x())) {
      // Not bit-identical: rounding reorders vertices at equal distance (a ring of the cap),
      // and the upwind average depends on the freeze order — within the DEM's own error.
      EXPECT_LE((ws.uv()[v] - base[v]).norm(), 5e-5);
    }
  }
}

TEST(DiscreteExponentialMap, RejectsBadInputWithAReason) {
  Cap c = make_cap(0.01, 0.002);
  const std::size_t n = c.mesh.vertices.size();
  DemWorkspace ws(n);
  const auto run = [&](const DemSeed& seed, double radius) {
    return compute_dem(c.adjacency, c.mesh.vertices, c.normals, seed, radius, ws);
  };
  EXPECT_EQ(run({static_cast<std::uint32_t>(n), Vec3::UnitX()}, 0.01), DemStatus::kSeedOutOfRange);
  EXPECT_EQ(run({0, Vec3::UnitX()}, 0.0), DemStatus::kBadRadius);
  EXPECT_EQ(run({0, Vec3::UnitX()}, -1.0), DemStatus::kBadRadius);
  EXPECT_EQ(run({0, Vec3::UnitX()}, std::nan("")), DemStatus::kBadRadius);
  EXPECT_EQ(run({0, Vec3::UnitZ()}, 0.01), DemStatus::kBadSeedAxis);  // along the seed normal
  EXPECT_EQ(run({0, Vec3(std::nan(""), 0, 0)}, 0.01), DemStatus::kBadSeedAxis);
  EXPECT_EQ(run({0, Vec3::Zero()}, 0.01), DemStatus::kBadSeedAxis);
  DemWorkspace small(n - 1);
  EXPECT_EQ(compute_dem(c.adjacency, c.mesh.vertices, c.normals, {0, Vec3::UnitX()}, 0.01, small),
            DemStatus::kSizeMismatch);
  EXPECT_EQ(compute_dem(c.adjacency, std::span<const Vec3>(c.mesh.vertices).first(n - 1),
                        c.normals, {0, Vec3::UnitX()}, 0.01, ws),
            DemStatus::kSizeMismatch);

  const std::size_t bad = n / 2;
  const Vec3 keep_p = c.mesh.vertices[bad];
  c.mesh.vertices[bad].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(run({0, Vec3::UnitX()}, 1.0), DemStatus::kNonFiniteInput);
  EXPECT_EQ(ws.failed_vertex(), bad);
  c.mesh.vertices[bad] = keep_p;
  const Vec3 keep_n = c.normals[bad];
  c.normals[bad] *= 1.1;
  EXPECT_EQ(run({0, Vec3::UnitX()}, 1.0), DemStatus::kBadNormal);
  EXPECT_EQ(ws.failed_vertex(), bad);
  c.normals[bad] = -c.normals[0];
  EXPECT_EQ(run({0, Vec3::UnitX()}, 1.0), DemStatus::kOppositeNormals);
  EXPECT_EQ(ws.failed_vertex(), bad);
  c.normals[bad] = keep_n;
  c.normals[0] *= std::nan("");
  EXPECT_EQ(run({0, Vec3::UnitX()}, 1.0), DemStatus::kNonFiniteInput);
  EXPECT_EQ(ws.failed_vertex(), 0U);
  for (auto s : {DemStatus::kOk, DemStatus::kSizeMismatch, DemStatus::kSeedOutOfRange,
                 DemStatus::kNonFiniteInput, DemStatus::kBadNormal, DemStatus::kBadSeedAxis,
                 DemStatus::kBadRadius, DemStatus::kOppositeNormals}) {
    EXPECT_NE(to_string(s), "unknown DEM status");
  }
}

TEST(MeshAdjacency, ListsEachNeighbourOnceAndRejectsBadIndices) {
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {0, 2, 3}};
  const MeshAdjacency a(5, tris);
  EXPECT_EQ(a.vertex_count(), 5U);
  EXPECT_EQ(a.edge_count(), 5U);
  EXPECT_EQ(a.neighbours(0).size(), 3U);
  EXPECT_EQ(a.neighbours(2).size(), 3U);
  EXPECT_EQ(a.neighbours(4).size(), 0U);
  const std::vector<std::array<int, 3>> bad{{0, 1, 7}};
  EXPECT_THROW(MeshAdjacency(5, bad), std::invalid_argument);
  const std::vector<std::array<int, 3>> negative{{0, -1, 2}};
  EXPECT_THROW(MeshAdjacency(5, negative), std::invalid_argument);
}

TEST(SeedAxisCarrier, StartsFromTheReferenceAndThenCarriesTheLastAxis) {
  SeedAxisCarrier carrier(Vec3(2.0, 0.0, 0.0));
  Vec3 axis;
  ASSERT_EQ(carrier.advance(Vec3::UnitZ(), axis), DemStatus::kOk);
  EXPECT_NEAR((axis - Vec3::UnitX()).norm(), 0.0, 1e-15);
  // Tilt the normal towards +x by 80°: re-projecting the fixed reference would be fine still,
  // but going on to 89° it would fail; the carried axis follows the surface instead.
  double angle = 0.0;
  for (int k = 0; k < 89; ++k) {
    angle += std::numbers::pi / 180.0;
    const Vec3 n(std::sin(angle), 0.0, std::cos(angle));
    ASSERT_EQ(carrier.advance(n, axis), DemStatus::kOk) << "step " << k;
    EXPECT_NEAR(axis.dot(n), 0.0, 1e-12);
    EXPECT_NEAR(axis.norm(), 1.0, 1e-12);
  }
  EXPECT_NEAR(axis.dot(Vec3(std::cos(angle), 0.0, -std::sin(angle))), 1.0, 1e-9);
  // A jump that puts the carried axis along the normal is refused and forgets nothing.
  const Vec3 before = carrier.axis();
  EXPECT_EQ(carrier.advance(before, axis), DemStatus::kBadSeedAxis);
  EXPECT_EQ(carrier.axis(), before);
  EXPECT_EQ(carrier.advance(Vec3(std::nan(""), 0, 1), axis), DemStatus::kBadSeedAxis);
  carrier.reset();
  EXPECT_FALSE(carrier.started());
  ASSERT_EQ(carrier.advance(Vec3::UnitZ(), axis), DemStatus::kOk);
  EXPECT_NEAR((axis - Vec3::UnitX()).norm(), 0.0, 1e-15);
}

TEST(SeedAxisCarrier, DoesNotSpinUnderAWobblingNormal) {
  // The seed normal wobbles ±10° around z for 1800 frames (60 s at 30 Hz); the axis must come
  // back to where it started when the normal does (projection is path-independent to first
  // order for small wobbles, and exactly so when the normal returns along the same path).
  SeedAxisCarrier carrier;
  Vec3 axis;
  ASSERT_EQ(carrier.advance(Vec3::UnitZ(), axis), DemStatus::kOk);
  const Vec3 start = axis;
  for (int k = 1; k <= 1800; ++k) {
    const double t = k / 30.0;
    const double a = 0.17 * std::sin(2.0 * std::numbers::pi * 0.5 * t);
    const Vec3 n(std::sin(a), 0.0, std::cos(a));
    ASSERT_EQ(carrier.advance(n, axis), DemStatus::kOk);
  }
  EXPECT_LE(std::acos(std::min(1.0, axis.dot(start))), 1e-3 * std::numbers::pi / 180.0);
}

}  // namespace
}  // namespace imp::dem
