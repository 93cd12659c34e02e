// Built-in mesher for a solid hemisphere (the tracked balloon of DESIGN.md section 7).
//
// Approach (docs/meshes.md has the measured quality): the upper half of the ball is cut
// into its four octants; each octant is the corner simplex {x, y, z ≥ 0, |x|+|y|+|z| ≤ 1}
// subdivided into n³ tetrahedra by the Freudenthal (Kuhn) triangulation of its integer lattice
// (n = number of layers along the radius), which conforms across the octant faces. Every node is
// then pushed radially from the L1 ball onto the Euclidean ball, x ↦ x·|x|₁/|x|₂, which keeps
// the centre, the axis points and the flat base plane where they are: the pole (0, 0, R) is a
// node exactly, and the flat face z = 0 stays flat. A few sweeps of quality-guarded smoothing
// (interior nodes in 3-D, base nodes within the base plane, spherical nodes along the sphere)
// even out the sizes. Base nodes (z = 0 in the hemisphere's frame) are flagged fixed.
// 4·n³ tetrahedra; the radial edges are R/n long, the mean edge is about 1.75·R/n (measured,
// see docs/meshes.md), so n = round(1.75·R / edge_length) makes the mean edge the target.
#pragma once

#include <Eigen/Core>

#include "host/mesh/tet_mesh.hpp"

namespace imp::host {

struct HemisphereSpec {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  ///< centre of the flat base [m]
  double radius_m = 0.10;                              ///< [m], > 0
  double edge_length_m = 0.022;  ///< target mean edge length [m], > 0 (0.022: 2048 tets at R = 0.1)
  int smoothing_sweeps = 4;      ///< 0 = raw radial projection
};

/// Mean edge length over radial layer thickness R/n, measured on the smoothed meshes.
inline constexpr double kMeanEdgePerLayer = 1.75;

/// Number of radial layers n the mesher uses for `spec`: max(1, round(1.75·R / edge)).
[[nodiscard]] int hemisphere_layers(const HemisphereSpec& spec);

/// Meshes the solid hemisphere {|x − c| ≤ R, z ≥ c_z} (pole at c + (0, 0, R)). Throws
/// std::invalid_argument for a non-positive radius or edge length, or more than 64 layers.
[[nodiscard]] TetMesh mesh_solid_hemisphere(const HemisphereSpec& spec);

/// Index of the node at the pole of a mesh made by mesh_solid_hemisphere.
[[nodiscard]] std::size_t hemisphere_pole_node(const TetMesh& mesh, const HemisphereSpec& spec);

}  // namespace imp::host
