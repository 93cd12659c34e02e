// The maps between the canonical spaces and the physical surface (paper Sec. IV-B, Fig. 3):
//   ψ : DCS → physical (eq. 7–8)      ψ⁻¹ : physical → DCS (eq. 11–13)
//   ζ : SCS → physical                ζ⁻¹ : physical → SCS
//   η : SCS → DCS                     η⁻¹ : DCS → SCS
// all through barycentric coordinates on the same triangle index, plus normal shading
// n = Σ bᵢ nᵢ (normalised), the normal offset and the tool frame (Sec. IV-C).
//
// ψ⁻¹ note: eq. (11) inverts [p1 p2 p3] as a 3×3 matrix, which is exact only for points on the
// plane through the origin and the triangle and is ill-conditioned near the origin. Here the
// barycentrics are those of the point's orthogonal projection onto the triangle's plane, and the
// signed normal distance is reported beside them.
//
// Every function is allocation-free. @note real-time safe
#pragma once

#include "shared/geometry/active_triangle.hpp"
#include "shared/geometry/mesh_model.hpp"
#include "shared/geometry/patch_index.hpp"

namespace imp::geo {

/// Which canonical space a point or a path lives in.
enum class Space : std::uint8_t { kScs = 0, kDcs = 1 };

/// A non-owning view of everything the maps need: the session's topology and index, one frame's
/// state and the grid built over that frame's DCS coordinates.
struct PatchView {
  const PatchTopology* topology = nullptr;
  const PatchIndex* index = nullptr;
  const PatchState* state = nullptr;
  const TriangleGrid* dcs_grid = nullptr;

  [[nodiscard]] CanonicalMesh canonical(Space space) const {
    if (space == Space::kScs) return {topology, index, topology->uv_scs.data(), &index->scs_grid};
    return {topology, index, state->uv_dcs.data(), dcs_grid};
  }
  [[nodiscard]] const Vec2* uv(Space space) const {
    return space == Space::kScs ? topology->uv_scs.data() : state->uv_dcs.data();
  }
  [[nodiscard]] const Triangle& triangle(TriangleIndex k) const {
    return topology->triangles[static_cast<std::size_t>(k)];
  }
};

/// Physical point Σ bᵢ pᵢ of triangle k — eq. (7) written with the barycentrics of eq. (6).
[[nodiscard]] Vec3 surface_position(const PatchView& view, TriangleIndex k, const Vec3& bary);

/// Curved (Phong-tessellated) point of triangle k: the flat point p = Σ bᵢ pᵢ moved by ½ of the
/// way to Σ bᵢ πᵢ(p), where πᵢ projects onto vertex i's tangent plane (Boubekeur and Alexa 2008,
/// shape factor ½). With vertex normals of a smooth surface this cancels the flat triangle's
/// leading-order sagitta (κ L²/8 at an edge's midpoint): a point on a sphere of radius R lies at
/// R + O(L⁴/R³) instead of R − O(L²/R). At the vertices and along the edges it depends only on
/// that vertex's or edge's data, so neighbouring triangles meet without a gap.
[[nodiscard]] Vec3 curved_surface_position(const PatchView& view, TriangleIndex k,
                                           const Vec3& bary);

/// d curved_surface_position for barycentric rates ḃ (Σ ḃᵢ = 0): with dp = Σ ḃᵢ pᵢ,
/// dp − ½ Σ bᵢ (dp·nᵢ) nᵢ + ½ Σ ḃᵢ πᵢ(p).
[[nodiscard]] Vec3 curved_surface_rate(const PatchView& view, TriangleIndex k, const Vec3& bary,
                                       const Vec3& bary_rate);

/// Shaded normal: normalise(Σ bᵢ nᵢ). On an edge the opposite coordinate is 0, so only the
/// shared vertices contribute and the normal is continuous across the edge. Falls back to the
/// face normal if the blend vanishes (opposite vertex normals).
[[nodiscard]] Vec3 shaded_normal(const PatchView& view, TriangleIndex k, const Vec3& bary);

/// Rate ṅ of the shaded normal when the barycentrics change at `bary_rate` (vertex normals
/// held): (I − nnᵀ) Σ ḃᵢ nᵢ / |Σ bᵢ nᵢ|. Zero where the blend vanishes (face-normal fallback).
[[nodiscard]] Vec3 shaded_normal_rate(const PatchView& view, TriangleIndex k, const Vec3& bary,
                                      const Vec3& bary_rate);

/// Barycentric rates ḃ of a point moving at `canonical_rate` through triangle k of `space`:
/// (ḃ₁, ḃ₂) = T_c⁻¹ u̇ with T_c = [u₁ − u₃, u₂ − u₃], ḃ₃ = −ḃ₁ − ḃ₂. Not finite for a
/// triangle that is degenerate in that space.
[[nodiscard]] Vec3 barycentric_rate(const PatchView& view, Space space, TriangleIndex k,
                                    const Vec2& canonical_rate);

/// The physical vector T_p (ḃ₁, ḃ₂) = ḃ₁ (p₁ − p₃) + ḃ₂ (p₂ − p₃) of triangle k: with
/// barycentric_rate() it carries a canonical direction or velocity to the surface (eq. 7).
[[nodiscard]] Vec3 surface_vector(const PatchView& view, TriangleIndex k, const Vec3& bary_rate);

/// Unit normal of triangle k's plane (right-hand rule, outward for a valid patch).
[[nodiscard]] Vec3 face_normal(const PatchView& view, TriangleIndex k);

/// Canonical point Σ bᵢ uᵢ in the given space.
[[nodiscard]] Vec2 canonical_point(const PatchView& view, Space space, TriangleIndex k,
                                   const Vec3& bary);

/// Orthogonal projection of a physical point onto triangle k's plane.
struct PlaneProjection {
  Vec3 bary = Vec3::Zero();       ///< of the foot point; may lie outside [0, 1]
  Vec3 foot = Vec3::Zero();       ///< the projected point
  double signed_distance_m = 0;   ///< (r − foot)·n_face: positive above the surface
};
[[nodiscard]] PlaneProjection project_onto_triangle(const PatchView& view, TriangleIndex k,
                                                    const Vec3& r);

/// A canonical point mapped to the surface.
struct SurfacePoint {
  Location location;               ///< active triangle and barycentrics in the canonical space
  Vec3 position = Vec3::Zero();    ///< on the surface, base frame [m]
  Vec3 normal = Vec3::UnitZ();     ///< shaded unit normal
};

/// ψ (space = kDcs) or ζ (space = kScs): canonical point → physical surface point.
/// Outside points are clamped to the patch boundary first (location.inside == false).
[[nodiscard]] SurfacePoint map_to_surface(const PatchView& view, Space space, const Vec2& p,
                                          TriangleIndex hint);

/// η (from = kScs) or η⁻¹ (from = kDcs): the same material point in the other canonical space.
[[nodiscard]] Vec2 map_between(const PatchView& view, Space from, const Vec2& p,
                               TriangleIndex hint, Location* location = nullptr);

/// ψ⁻¹ (to = kDcs) or ζ⁻¹ (to = kScs) for a physical point known to lie on triangle k:
/// the canonical point of its orthogonal projection (see the note at the top).
[[nodiscard]] Vec2 map_to_canonical(const PatchView& view, Space to, TriangleIndex k,
                                    const Vec3& r, double* signed_distance_m = nullptr);

/// A pose in the robot base frame.
struct Pose {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();  ///< columns: the frame's x, y, z axes in the base frame
};

/// The triangle's reference tangent carried to physical space through the triangle's Jacobian:
/// Group A uses the x-axis of the planning space (T_p·T_c⁻¹·e_x); Group B uses the SCS principal
/// direction (T_p·T_sc⁻¹·t_sc, which equals T_p·T_dc⁻¹ applied to its η-image in DCS).
[[nodiscard]] Vec3 physical_tangent(const PatchView& view, Space space, TriangleIndex k,
                                    TangentGroup group);

/// Tool orientation from the shaded normal n and a tangent: z = −n, x = the tangent
/// orthonormalised against n, y = z × x (right-handed), then rotated by `spin_rad` about z.
/// A tangent parallel to n is replaced by a deterministic perpendicular.
[[nodiscard]] Mat3 tool_rotation(const Vec3& n, const Vec3& tangent, double spin_rad);

/// The desired tool pose at a located canonical point: position = surface point + offset·n
/// (offset > 0 above the surface, < 0 below it), orientation from tool_rotation().
[[nodiscard]] Pose surface_pose(const PatchView& view, Space space, const Location& location,
                                double offset_m, TangentGroup group, double spin_rad);

}  // namespace imp::geo
