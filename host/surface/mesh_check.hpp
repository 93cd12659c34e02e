// Checks that a triangle surface mesh is fit for the parameterisation and patch stages: indices
// in range, no degenerate faces, an edge-manifold and vertex-manifold surface with a consistent
// orientation, and (when asked) a single connected piece.
//
// Host-side, configuration-time code: allocates O(triangles) scratch and throws.
#pragma once

#include "host/surface/mesh_source.hpp"
#include "host/surface/triangle_mesh.hpp"

namespace imp::host {

struct SurfaceCheckOptions {
  /// Demand one edge-connected component (vertices that belong to no face are ignored).
  bool require_connected = true;
  /// A face is degenerate when its area is below this fraction of the square of its longest
  /// edge (an equilateral triangle has 0.433). Same threshold as geo::kMinRelativeArea.
  double min_relative_area = 1e-6;
};

/// Throws SurfaceMeshError for the first problem found, in this order: a vertex index out of
/// range, a degenerate face (repeated corner or near-zero area), a non-manifold edge (shared by
/// more than two faces), an inconsistently oriented edge (two faces traversing it the same
/// way), a non-manifold vertex (its faces form more than one fan), more than one connected
/// component. The message names the file, line and element via `source` (which may be empty).
void check_surface_mesh(const TriangleMesh& mesh, const MeshSource& source,
                        const SurfaceCheckOptions& options = {});

}  // namespace imp::host
