// Active-triangle lookup in a 2-D canonical mesh (SCS or DCS): which triangle contains a path
// point, and its barycentric coordinates (eq. 5–6, the selection functions ξ_k of eq. 9).
//
// The usual case is O(1): walk from the previous tick's triangle towards the point along the
// barycentric signs. When the walk fails (long jump, concave boundary, step limit) the uniform
// grid answers. Shared edges and vertices are resolved deterministically — the paper's
// "heuristic function": among all triangles that contain the point within kBaryTolerance, the
// one with the smallest index — so the answer depends on the point only, never on the hint.
// Points outside the patch are reported as such and clamped to the nearest boundary point.
#pragma once

#include <cstdint>

#include "shared/geometry/mesh_model.hpp"
#include "shared/geometry/patch_index.hpp"

namespace imp::geo {

/// Barycentric tolerance: a triangle contains p when every coordinate is ≥ −kBaryTolerance.
inline constexpr double kBaryTolerance = 1e-12;
/// Walk steps before the grid takes over.
inline constexpr int kMaxWalkSteps = 32;

/// A canonical mesh: the topology's triangles with one set of 2-D coordinates (uv_scs or
/// uv_dcs), the adjacency, and a grid built over the same coordinates.
struct CanonicalMesh {
  const PatchTopology* topology = nullptr;
  const PatchIndex* index = nullptr;
  const Vec2* uv = nullptr;
  const TriangleGrid* grid = nullptr;
};

/// Barycentric coordinates of p in triangle (a, b, c), eq. (6): [b1 b2]ᵀ = T⁻¹(p − c), b3 = 1 − b1 − b2.
/// @pre the triangle is not degenerate. @note real-time safe
[[nodiscard]] Vec3 barycentric(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& p);

enum class LookupPath : std::uint8_t {
  kWalk,      ///< found by walking from the hint
  kGrid,      ///< found by the grid fallback
  kClamped,   ///< outside the patch: clamped to the nearest boundary point
};

struct Location {
  TriangleIndex triangle = kNoTriangle;
  Vec3 bary = Vec3::Zero();  ///< ≥ 0 and summing to 1 (tolerance-level negatives set to 0)
  Vec2 point = Vec2::Zero(); ///< the query point, or its clamp onto the boundary when outside
  bool inside = false;
  LookupPath path = LookupPath::kWalk;
  std::uint8_t walk_steps = 0;
};

/// Finds the active triangle of p. `hint` is the previous answer (kNoTriangle: none).
/// @pre mesh is complete (topology, index, uv, grid) and was validated.
/// @note real-time safe: no allocation; O(1) typical, bounded by the grid cell's list or the
///       boundary length otherwise.
[[nodiscard]] Location locate(const CanonicalMesh& mesh, const Vec2& p, TriangleIndex hint);

/// Reference implementation: tests every triangle, then every boundary edge. Same rules, so it
/// must agree with locate() exactly. For tests and validation, O(triangles).
[[nodiscard]] Location locate_brute_force(const CanonicalMesh& mesh, const Vec2& p);

}  // namespace imp::geo
