// Derived, configuration-time structures of a patch topology: triangle adjacency, vertex fans,
// the boundary, and a uniform grid over a canonical space for the lookup's fallback.
//
// Built off the control thread whenever a topology (PatchIndex, SCS grid) or a snapshot (DCS
// grid) arrives; queried allocation-free. Capacities are fixed so that these objects can live in
// preallocated slots of a lock-free handoff.
#pragma once

#include <array>
#include <cstdint>

#include "shared/geometry/mesh_model.hpp"

namespace imp::geo {

/// Grid capacities: at most kMaxGridCells cells and kMaxGridRefs (cell, triangle) entries; the
/// builder coarsens the grid until the triangles fit.
inline constexpr std::size_t kMaxGridCells = 128 * 128;
inline constexpr std::size_t kMaxGridRefs = 8 * kMaxTriangles;
/// A disc-like triangulation has fewer boundary edges than 2 × vertices.
inline constexpr std::size_t kMaxBoundaryEdges = 2 * kMaxVertices;

/// Uniform grid over the bounding box of a 2-D mesh: cell c lists every triangle whose (slightly
/// enlarged) bounding box overlaps it, so a point's cell lists every triangle that contains it.
struct TriangleGrid {
  Vec2 origin = Vec2::Zero();
  double inv_cell_size = 0.0;  ///< cells per metre
  std::uint32_t nx = 0;
  std::uint32_t ny = 0;
  std::uint32_t ref_count = 0;
  std::array<std::uint32_t, kMaxGridCells + 1> cell_begin{};
  std::array<std::uint16_t, kMaxGridRefs> refs{};  ///< triangle indices (< 65536)

  [[nodiscard]] bool empty() const { return nx == 0; }
  void reset() {
    origin = Vec2::Zero();
    inv_cell_size = 0.0;
    nx = ny = ref_count = 0;
  }
};
static_assert(kMaxTriangles <= 65536, "grid refs are 16-bit triangle indices");

/// A boundary edge: triangle `triangle`, the edge opposite its local vertex `opposite`.
struct BoundaryEdge {
  std::uint16_t triangle = 0;
  std::uint8_t opposite = 0;
};

struct PatchIndex {
  std::uint32_t vertex_count = 0;
  std::uint32_t triangle_count = 0;
  /// neighbor[k][i]: the triangle across the edge of k opposite its vertex i, or kNoTriangle.
  std::array<std::array<TriangleIndex, 3>, kMaxTriangles> neighbor{};
  /// Triangles around each vertex: fan[fan_begin[v] .. fan_begin[v + 1]).
  std::array<std::uint32_t, kMaxVertices + 1> fan_begin{};
  std::array<std::uint16_t, 3 * kMaxTriangles> fan{};
  std::uint32_t boundary_count = 0;
  std::array<BoundaryEdge, kMaxBoundaryEdges> boundary{};
  /// Grid over the SCS (static for the session).
  TriangleGrid scs_grid;
};

/// Why building an index failed.
enum class IndexError : std::uint8_t { kOk = 0, kTooManyBoundaryEdges, kNonManifold, kGridOverflow };

/// Builds adjacency, fans, boundary and the SCS grid of a validated topology into `index`.
/// Configuration time (allocates scratch); not for the control thread.
[[nodiscard]] IndexError build_patch_index(const PatchTopology& topology, PatchIndex& index);

/// Builds a grid over the canonical coordinates `uv` of the topology's triangles.
/// Allocation-free (two passes over the triangles); about 0.1 ms for 8192 triangles.
[[nodiscard]] IndexError build_triangle_grid(const PatchTopology& topology, const Vec2* uv,
                                             TriangleGrid& grid);

}  // namespace imp::geo
