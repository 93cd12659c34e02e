// Readers for triangle surface meshes in OFF, PLY (ASCII and binary little-endian) and OBJ.
//
// Polygons with more than three corners are fan-triangulated (corner 0, i, i+1), keeping their
// winding. Coordinates are taken as written (the tool that uses them decides the unit; the imp
// tools assume metres). The readers reject what they cannot represent — syntax errors, wrong
// counts, indices out of range, polygons with fewer than three corners, non-finite coordinates —
// with a SurfaceMeshError naming the file and the line. Geometric and topological problems
// (degenerate faces, non-manifold elements, orientation, connectivity) are the business of
// check_surface_mesh() in mesh_check.hpp.
//
// Host-side, configuration-time code: allocates and throws.
#pragma once

#include <istream>
#include <string>

#include "host/surface/mesh_source.hpp"
#include "host/surface/triangle_mesh.hpp"

namespace imp::host {

/// A mesh together with where its elements came from.
struct SurfaceMeshFile {
  TriangleMesh mesh;
  MeshSource source;
};

/// Reads `path`, choosing the format by its extension (.off, .ply, .obj; case-insensitive).
/// @throws SurfaceMeshError when the file cannot be opened, the extension is unknown or the
///         content is malformed.
[[nodiscard]] SurfaceMeshFile read_surface_mesh(const std::string& path);

/// Format-specific readers; `name` stands for the file name in messages. The PLY reader needs a
/// stream opened in binary mode for binary files.
[[nodiscard]] SurfaceMeshFile read_off(std::istream& in, const std::string& name);
[[nodiscard]] SurfaceMeshFile read_ply(std::istream& in, const std::string& name);
[[nodiscard]] SurfaceMeshFile read_obj(std::istream& in, const std::string& name);

/// Writes an ASCII OFF file (used by tests and tools to hand meshes to other programs).
/// @throws SurfaceMeshError when the file cannot be written.
void write_off(const TriangleMesh& mesh, const std::string& path);

}  // namespace imp::host
