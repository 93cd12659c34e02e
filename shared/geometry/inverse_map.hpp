// The inverse map for demonstrations (paper Sec. V-C2, Fig. 9): a physical tool position → the
// surface point it hovers over (or presses into) along the shaded normal → SCS/DCS coordinates
// and the signed normal offset. It inverts exactly what surface_pose() does:
//   x = Σ bᵢ pᵢ + d · normalise(Σ bᵢ nᵢ)
// so a canonical path mapped out at an offset and back returns to itself on the same mesh.
//
// Search: the nearest point on the mesh, by descent from the previous answer over vertex fans
// (bounded), then Newton on (b1, b2, d) in that triangle, moving to a neighbour when the
// solution leaves it.
#pragma once

#include <array>
#include <cstdint>

#include "shared/geometry/surface_map.hpp"

namespace imp::geo {

/// Triangles examined by the descent from the hint, at most.
inline constexpr std::size_t kMaxInverseSearch = 256;

/// Scratch of the inverse map, sized once (32 KiB).
struct InverseMapWorkspace {
  std::array<std::uint32_t, kMaxTriangles> visit_stamp{};
  std::uint32_t stamp = 0;
};

struct InverseResult {
  bool ok = false;               ///< false: non-finite input or Newton did not converge
  TriangleIndex triangle = kNoTriangle;
  Vec3 bary = Vec3::Zero();
  double offset_m = 0.0;         ///< signed distance along the shaded normal
  Vec2 uv_scs = Vec2::Zero();
  Vec2 uv_dcs = Vec2::Zero();
  bool inside = false;           ///< the foot point lies on the patch (not clamped to its rim)
  double residual_m = 0.0;       ///< |Σ bᵢ pᵢ + d·n(b) − x| at the solution
  std::uint16_t triangles_searched = 0;
};

/// Inverts a physical point. `hint` = previous answer; kNoTriangle searches every triangle
/// (first call of a recording). @note real-time safe (bounded; no allocation)
[[nodiscard]] InverseResult invert_surface_point(const PatchView& view, const Vec3& x,
                                                 TriangleIndex hint, InverseMapWorkspace& ws);

/// Closest point of triangle (a, b, c) to p, with its barycentric coordinates.
[[nodiscard]] Vec3 closest_point_on_triangle(const Vec3& a, const Vec3& b, const Vec3& c,
                                             const Vec3& p, Vec3* bary = nullptr);

}  // namespace imp::geo
