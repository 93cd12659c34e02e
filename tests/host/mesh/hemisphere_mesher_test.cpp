#include "host/mesh/hemisphere_mesher.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "host/mesh/shell_sector_mesher.hpp"
#include "host/mesh/surface_extraction.hpp"

namespace imp::host {
namespace {

HemisphereSpec balloon() {
  HemisphereSpec s;
  s.centre_m = {0.26, 0.025, 0.08};
  s.radius_m = 0.10;
  s.edge_length_m = 0.022;
  return s;
}

TEST(HemisphereMesher, DefaultBalloonHasAbout2000GoodTets) {
  const HemisphereSpec s = balloon();
  const TetMesh m = mesh_solid_hemisphere(s);
  EXPECT_NO_THROW(validate(m, "hemisphere"));
  EXPECT_EQ(hemisphere_layers(s), 8);
  EXPECT_EQ(m.tet_count(), 4u * 8u * 8u * 8u);
  const TetQuality q = measure_quality(m);
  EXPECT_GT(q.min_radius_ratio, 0.5);
  EXPECT_GT(q.min_dihedral_deg, 25.0);
  EXPECT_LT(q.max_dihedral_deg, 140.0);
  EXPECT_NEAR(q.mean_edge_m, s.edge_length_m, 0.15 * s.edge_length_m);
  // The inscribed polyhedron loses a little volume to the curved surface.
  const double exact = 2.0 / 3.0 * M_PI * std::pow(s.radius_m, 3);
  EXPECT_LT(q.total_volume_m3, exact);
  EXPECT_GT(q.total_volume_m3, 0.97 * exact);
}

TEST(HemisphereMesher, PoleIsANodeExactly) {
  const HemisphereSpec s = balloon();
  const TetMesh m = mesh_solid_hemisphere(s);
  const std::size_t pole = hemisphere_pole_node(m, s);
  EXPECT_EQ(m.nodes[pole], (s.centre_m + Eigen::Vector3d(0, 0, s.radius_m)).eval());
}

TEST(HemisphereMesher, BaseNodesAreExactlyTheFixedOnes) {
  const HemisphereSpec s = balloon();
  const TetMesh m = mesh_solid_hemisphere(s);
  std::size_t on_base = 0;
  for (std::size_t i = 0; i < m.node_count(); ++i) {
    const bool base = std::abs(m.nodes[i].z() - s.centre_m.z()) < 1e-12;
    on_base += base ? 1u : 0u;
    EXPECT_EQ(m.fixed[i] != 0, base) << "node " << i;
  }
  EXPECT_EQ(on_base, m.fixed_count());
  EXPECT_GT(on_base, 100u);
}

TEST(HemisphereMesher, SurfaceNodesLieOnTheSphereOrTheBase) {
  const HemisphereSpec s = balloon();
  const TetMesh m = mesh_solid_hemisphere(s);
  const SurfaceMesh surface = extract_surface(m);
  std::size_t on_sphere = 0;
  for (int n : surface.vertex_nodes) {
    const Eigen::Vector3d d = m.nodes[static_cast<std::size_t>(n)] - s.centre_m;
    const bool sphere = std::abs(d.norm() - s.radius_m) < 1e-12;
    const bool base = std::abs(d.z()) < 1e-12;
    EXPECT_TRUE(sphere || base) << "node " << n << " at r = " << d.norm();
    on_sphere += sphere ? 1u : 0u;
  }
  // Euler: a closed triangulated sphere has 2V − 4 triangles.
  EXPECT_EQ(surface.triangles.size(), 2 * surface.vertex_count() - 4);
  EXPECT_GT(on_sphere, 100u);
}

TEST(HemisphereMesher, TetCountGrowsWithTheCubeOfTheLayers) {
  HemisphereSpec s = balloon();
  s.edge_length_m = s.radius_m * kMeanEdgePerLayer / 17.0;
  const TetMesh m = mesh_solid_hemisphere(s);
  EXPECT_EQ(m.tet_count(), 4u * 17u * 17u * 17u);
  EXPECT_NO_THROW(validate(m, "fine hemisphere"));
  EXPECT_GT(measure_quality(m).min_radius_ratio, 0.45);
}

TEST(HemisphereMesher, RejectsBadSpecs) {
  HemisphereSpec s = balloon();
  s.radius_m = -1.0;
  EXPECT_THROW((void)mesh_solid_hemisphere(s), std::invalid_argument);
  s = balloon();
  s.edge_length_m = 0.0;
  EXPECT_THROW((void)mesh_solid_hemisphere(s), std::invalid_argument);
  s.edge_length_m = 1e-5;
  EXPECT_THROW((void)mesh_solid_hemisphere(s), std::invalid_argument);
}

TEST(ShellOctantMesher, FillsTheOctantOfTheShell) {
  ShellOctantSpec s;
  s.inner_radius_m = 1.0;
  s.outer_radius_m = 2.0;
  s.surface_divisions = 6;
  s.radial_layers = 5;
  const TetMesh m = mesh_spherical_shell_octant(s);
  EXPECT_NO_THROW(validate(m, "shell"));
  EXPECT_EQ(m.tet_count(), 3u * 36u * 5u);
  const double exact = M_PI / 6.0 * (8.0 - 1.0);
  const TetQuality q = measure_quality(m);
  EXPECT_NEAR(q.total_volume_m3, exact, 0.05 * exact);
  EXPECT_GT(q.min_radius_ratio, 0.2);
  // Conforming: the outer surface is one closed triangulated sphere-like surface.
  const SurfaceMesh surface = extract_surface(m);
  EXPECT_EQ(surface.triangles.size(), 2 * surface.vertex_count() - 4);
}

}  // namespace
}  // namespace imp::host
