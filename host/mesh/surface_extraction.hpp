// The outer surface of a tetrahedral mesh: faces that belong to exactly one tetrahedron,
// oriented counter-clockwise seen from outside, with area-weighted vertex normals.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "host/mesh/tet_mesh.hpp"
#include "host/surface/triangle_mesh.hpp"

namespace imp::host {

struct SurfaceMesh {
  std::vector<std::array<int, 3>> triangles;  ///< node indices, counter-clockwise from outside
  std::vector<int> vertex_nodes;              ///< nodes used by `triangles`, ascending
  std::vector<int> node_to_vertex;            ///< per node: index into vertex_nodes, or -1

  [[nodiscard]] std::size_t vertex_count() const { return vertex_nodes.size(); }
};

struct SurfaceOptions {
  /// Leave out faces whose three nodes are all fixed (the object's base, which the camera never
  /// sees and the DEM must not walk onto).
  bool exclude_fixed_base = false;
};

/// Boundary faces of `mesh`. Throws std::invalid_argument if a face is shared by more than two
/// tetrahedra (not a manifold solid). Precondition: validate(mesh) passes.
[[nodiscard]] SurfaceMesh extract_surface(const TetMesh& mesh, const SurfaceOptions& options = {});

/// Unit outward normal per surface node: the normalised sum of the adjacent triangles' normals
/// weighted by their areas; zero for nodes not on the surface (and for isolated degenerate
/// vertices). `node_positions` and `normals` have one entry per mesh node [m].
/// @note allocation-free.
void compute_vertex_normals(std::span<const Eigen::Vector3d> node_positions,
                            const SurfaceMesh& surface, std::span<Eigen::Vector3d> normals);

/// A compact copy: vertex i is node surface.vertex_nodes[i].
[[nodiscard]] TriangleMesh to_triangle_mesh(std::span<const Eigen::Vector3d> node_positions,
                                            const SurfaceMesh& surface);

}  // namespace imp::host
