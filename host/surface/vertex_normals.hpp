// Vertex normals of a triangle surface: the angle-weighted average of the incident face normals
// (Thürmer & Wüthrich 1998), which does not depend on how a polygon was split into triangles.
#pragma once

#include <span>

#include <Eigen/Core>

#include "host/surface/triangle_mesh.hpp"

namespace imp::host {

/// Writes one unit normal per vertex into `normals` (size = vertex count), pointing to the side
/// from which the triangles are counter-clockwise. Vertices in no triangle, or whose faces
/// cancel, get (0, 0, 0). Allocation-free; O(triangles).
/// @pre normals.size() == mesh.vertices.size() and every index is in range.
void compute_vertex_normals(const TriangleMesh& mesh, std::span<Eigen::Vector3d> normals);

/// Same, for a mesh whose positions are held separately (the FEM surface: fixed triangles,
/// positions updated every frame). Allocation-free.
/// @pre normals.size() == positions.size()
void compute_vertex_normals(std::span<const Eigen::Vector3d> positions,
                            std::span<const std::array<int, 3>> triangles,
                            std::span<Eigen::Vector3d> normals);

}  // namespace imp::host
