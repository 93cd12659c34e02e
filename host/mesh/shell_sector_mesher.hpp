// A structured mesh of one octant of a thick spherical shell {a ≤ |x| ≤ b, x, y, z ≥ 0}, centred
// at the origin: the reference problem of the Lamé test (a hollow sphere under internal
// pressure, solved on the octant with symmetry conditions on the planes x = 0, y = 0, z = 0).
//
// The octant of the unit sphere is triangulated as the octahedron face {i + j + k = m} of the
// integer lattice projected onto the sphere (m = surface_divisions, m² triangles); radial layers
// at equally spaced radii turn each triangle into prisms, each split into three tetrahedra by the
// rule "diagonals start at the lower-numbered surface vertex", which makes neighbouring prisms
// conform. 3·m²·radial_layers tetrahedra. Nodes on the planes x = 0, y = 0 and z = 0 have that
// coordinate exactly zero. No node is flagged fixed.
#pragma once

#include "host/mesh/tet_mesh.hpp"

namespace imp::host {

struct ShellOctantSpec {
  double inner_radius_m = 1.0;  ///< a > 0
  double outer_radius_m = 2.0;  ///< b > a
  int surface_divisions = 8;    ///< m ≥ 1
  int radial_layers = 8;        ///< ≥ 1
};

/// Throws std::invalid_argument for radii or counts out of range.
[[nodiscard]] TetMesh mesh_spherical_shell_octant(const ShellOctantSpec& spec);

}  // namespace imp::host
