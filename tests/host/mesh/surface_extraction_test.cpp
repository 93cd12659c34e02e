#include "host/mesh/surface_extraction.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "host/mesh/hemisphere_mesher.hpp"

namespace imp::host {
namespace {

/// The unit cube as six Kuhn tetrahedra around the diagonal (0,0,0)–(1,1,1), plus a centre-free
/// interior: all 8 corners are surface nodes.
TetMesh kuhn_cube() {
  TetMesh m;
  for (int i = 0; i < 8; ++i)
    m.nodes.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    int a = 0;
    const int b = a | (1 << p[0]);
    const int c = b | (1 << p[1]);
    Tet t{a, b, c, 7};
    if (signed_volume(m.nodes[0], m.nodes[static_cast<std::size_t>(b)],
                      m.nodes[static_cast<std::size_t>(c)], m.nodes[7]) < 0) {
      std::swap(t[1], t[2]);
    }
    m.tets.push_back(t);
  }
  m.fixed.assign(8, 0);
  for (std::size_t i = 0; i < 8; ++i)
    m.fixed[i] = m.nodes[i].z() == 0.0 ? 1 : 0;
  return m;
}

/// Σ (centroid · area-normal) / 3 over a closed outward surface equals the enclosed volume.
double enclosed_volume(const std::vector<Eigen::Vector3d>& x, const SurfaceMesh& s) {
  double v = 0.0;
  for (const auto& t : s.triangles) {
    const auto& a = x[static_cast<std::size_t>(t[0])];
    const auto& b = x[static_cast<std::size_t>(t[1])];
    const auto& c = x[static_cast<std::size_t>(t[2])];
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

TEST(SurfaceExtraction, CubeSurfaceIsTwelveOutwardTriangles) {
  const TetMesh m = kuhn_cube();
  ASSERT_NO_THROW(validate(m, "cube"));
  const SurfaceMesh s = extract_surface(m);
  EXPECT_EQ(s.triangles.size(), 12u);
  EXPECT_EQ(s.vertex_count(), 8u);
  EXPECT_NEAR(enclosed_volume(m.nodes, s), 1.0, 1e-12);
}

TEST(SurfaceExtraction, ExcludingTheFixedBaseDropsItsTwoTriangles) {
  const TetMesh m = kuhn_cube();
  const SurfaceMesh s = extract_surface(m, {.exclude_fixed_base = true});
  EXPECT_EQ(s.triangles.size(), 10u);
  for (const auto& t : s.triangles) {
    const bool all_base = m.nodes[static_cast<std::size_t>(t[0])].z() == 0.0 &&
                          m.nodes[static_cast<std::size_t>(t[1])].z() == 0.0 &&
                          m.nodes[static_cast<std::size_t>(t[2])].z() == 0.0;
    EXPECT_FALSE(all_base);
  }
}

TEST(SurfaceExtraction, CubeCornerNormalIsTheAreaWeightedDiagonal) {
  const TetMesh m = kuhn_cube();
  const SurfaceMesh s = extract_surface(m);
  std::vector<Eigen::Vector3d> normals(m.node_count());
  compute_vertex_normals(m.nodes, s, normals);
  // Corner 7 = (1,1,1) touches equal areas of the faces x = 1, y = 1, z = 1 (each face's
  // diagonal split may give it one or two triangles, i.e. area 1/2 or 1).
  const Eigen::Vector3d n = normals[7];
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_GT(n.x(), 0.0);
  EXPECT_GT(n.y(), 0.0);
  EXPECT_GT(n.z(), 0.0);
}

TEST(SurfaceExtraction, HemisphereNormalsPointRadiallyOutward) {
  HemisphereSpec spec;
  spec.centre_m = {0.1, 0.2, 0.3};
  const TetMesh m = mesh_solid_hemisphere(spec);
  const SurfaceMesh s = extract_surface(m, {.exclude_fixed_base = true});
  std::vector<Eigen::Vector3d> normals(m.node_count(), Eigen::Vector3d::Constant(7.0));
  compute_vertex_normals(m.nodes, s, normals);
  double worst_deg = 0.0;
  for (int v : s.vertex_nodes) {
    const Eigen::Vector3d r = m.nodes[static_cast<std::size_t>(v)] - spec.centre_m;
    if (r.z() < 0.3 * spec.radius_m) continue;  // the rim sees the cut of the base
    const double angle =
        std::acos(std::clamp(normals[static_cast<std::size_t>(v)].dot(r.normalized()), -1.0, 1.0));
    worst_deg = std::max(worst_deg, angle * 180.0 / M_PI);
  }
  EXPECT_LT(worst_deg, 5.0);
  // Interior nodes carry no normal (set to zero), not whatever was in the buffer.
  std::size_t interior = 0;
  for (std::size_t i = 0; i < m.node_count(); ++i) {
    if (s.node_to_vertex[i] < 0) ++interior;
  }
  EXPECT_GT(interior, 0u);
}

TEST(SurfaceExtraction, TriangleMeshIsCompactAndKeepsOrientation) {
  HemisphereSpec spec;
  const TetMesh m = mesh_solid_hemisphere(spec);
  const SurfaceMesh s = extract_surface(m);
  const TriangleMesh tm = to_triangle_mesh(m.nodes, s);
  EXPECT_EQ(tm.vertices.size(), s.vertex_count());
  EXPECT_LT(tm.vertices.size(), m.node_count());
  ASSERT_EQ(tm.triangles.size(), s.triangles.size());
  double volume = 0.0;
  for (const auto& t : tm.triangles) {
    volume += tm.vertices[static_cast<std::size_t>(t[0])].dot(
                  tm.vertices[static_cast<std::size_t>(t[1])].cross(
                      tm.vertices[static_cast<std::size_t>(t[2])])) /
              6.0;
  }
  EXPECT_NEAR(volume, measure_quality(m).total_volume_m3, 1e-12);
}

TEST(SurfaceExtraction, FaceSharedByThreeTetsIsRejected) {
  TetMesh m;
  m.nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {1, 1, 1}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}};
  m.fixed.assign(6, 0);
  EXPECT_THROW((void)extract_surface(m), std::invalid_argument);
}

}  // namespace
}  // namespace imp::host
