// Where the elements of a surface mesh came from, so that every message about a bad mesh can
// name the file and the line (or, for binary data, the element index) of the culprit.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace imp::host {

/// Provenance of a TriangleMesh read from a file. The vectors are parallel to the mesh's
/// vertices and triangles; an empty MeshSource (a mesh built in memory, e.g. the FEM surface)
/// makes messages name element indices only.
struct MeshSource {
  std::string file;              ///< the path as given; empty for an in-memory mesh
  std::vector<int> vertex_line;  ///< 1-based text line of each vertex; 0 = binary / unknown
  std::vector<int> face_line;    ///< 1-based text line of the polygon each triangle came from
  std::vector<int> face_index;   ///< 0-based index of the source polygon of each triangle

  /// "bunny.off:17 (vertex 12)", "bunny.ply (vertex 12)" or "vertex 12".
  [[nodiscard]] std::string where_vertex(int vertex) const;
  /// "bunny.off:40 (face 3)", "bunny.ply (face 3)" or "triangle 3"; a fan-triangulated polygon
  /// is named by its source face.
  [[nodiscard]] std::string where_triangle(int triangle) const;
  /// "bunny.off" or "mesh" for an in-memory mesh.
  [[nodiscard]] std::string name() const;
};

/// A malformed or unsuitable surface mesh; the message names the file, line and element.
class SurfaceMeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace imp::host
