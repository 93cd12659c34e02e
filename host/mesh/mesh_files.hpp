// Loading and saving tetrahedral meshes: TetGen .node/.ele and Gmsh .msh (ASCII v2.2 and v4.1).
//
// Only linear tetrahedra make the volume mesh. Gmsh files may also hold the point, line and
// triangle elements Gmsh writes for physical groups: they are not part of the volume, but when
// they belong to `fixed_physical_tag` their nodes are flagged fixed. Every other element type
// (quadratic tetrahedra, hexahedra, prisms, …) is an error, as are binary files, counts that do
// not match the data, node indices out of range, repeated, inverted (negative volume) or
// degenerate tetrahedra. Errors are MeshFileError with the file name and line number.
//
// Node order of a tetrahedron follows both tools' convention (and TetMesh's): positive volume.
#pragma once

#include <string>
#include <string_view>

#include "host/mesh/tet_mesh.hpp"

namespace imp::host {

struct MeshLoadOptions {
  /// TetGen: nodes whose boundary marker equals this are fixed (ignored when negative or when
  /// the .node file has no markers).
  long long fixed_marker = -1;
  /// Gmsh: nodes of elements in this physical group are fixed (ignored when negative).
  long long fixed_physical_tag = -1;
};

/// Reads `<base>.node` and `<base>.ele`.
[[nodiscard]] TetMesh load_tetgen(const std::string& base_path,
                                  const MeshLoadOptions& options = {});
/// The same from text; `node_name` / `ele_name` stand for the files in messages.
[[nodiscard]] TetMesh parse_tetgen(std::string_view node_text, std::string_view node_name,
                                   std::string_view ele_text, std::string_view ele_name,
                                   const MeshLoadOptions& options = {});

[[nodiscard]] TetMesh load_gmsh(const std::string& path, const MeshLoadOptions& options = {});
[[nodiscard]] TetMesh parse_gmsh(std::string_view text, std::string_view name,
                                 const MeshLoadOptions& options = {});

/// Loads by extension: ".msh" → Gmsh, ".node" or ".ele" → TetGen (the other file beside it).
[[nodiscard]] TetMesh load_tet_mesh(const std::string& path, const MeshLoadOptions& options = {});

/// TetGen text, 0-based, with a boundary marker per node (1 = fixed, 0 = free), so that
/// fixed_marker = 1 reads the flags back. Coordinates printed with 17 significant digits.
[[nodiscard]] std::string to_tetgen_node(const TetMesh& mesh);
[[nodiscard]] std::string to_tetgen_ele(const TetMesh& mesh);
void save_tetgen(const TetMesh& mesh, const std::string& base_path);

enum class GmshVersion { kV2, kV41 };
/// Gmsh ASCII text: the tetrahedra in physical volume 1, each fixed node as a point element in
/// physical group `fixed_tag` (so fixed_physical_tag = fixed_tag reads the flags back).
[[nodiscard]] std::string to_gmsh(const TetMesh& mesh, GmshVersion version, int fixed_tag = 100);
void save_gmsh(const TetMesh& mesh, const std::string& path, GmshVersion version,
               int fixed_tag = 100);

}  // namespace imp::host
