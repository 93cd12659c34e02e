// The fixed-capacity model of the tracked surface patch, shared by host and target.
//
// A patch has a constant topology for a whole tracking session (the FEM tracker keeps the vertex
// and triangle count constant, which is what makes the maps bijective — paper Sec. IV-B):
//   PatchTopology — triangles, the Static Canonical Space (SCS) coordinates of each vertex, the
//                   per-triangle reference tangents, the seed vertex. Sent once per session.
//   PatchState    — per frame: physical vertex positions (robot base frame), vertex normals and
//                   the Dynamic Canonical Space (DCS) coordinates. Sent at camera rate.
// Units: metres. Canonical coordinates are the Discrete Exponential Map's normal coordinates, so
// lengths in SCS/DCS approximate geodesic lengths on the surface.
//
// Both structs are plain data of fixed size (no heap); capacities come from protocol/.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "protocol/capacities.hpp"

namespace imp::geo {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline constexpr std::size_t kMaxVertices = proto::kMaxPatchVertices;
inline constexpr std::size_t kMaxTriangles = proto::kMaxPatchTriangles;

using VertexIndex = std::uint16_t;
using TriangleIndex = std::int32_t;
inline constexpr TriangleIndex kNoTriangle = -1;

/// Vertex indices of one triangle, counter-clockwise in the canonical spaces (seen from +z) and
/// with the outward normal by the right-hand rule in physical space.
using Triangle = std::array<VertexIndex, 3>;

/// How the reference tangent of each triangle is chosen (paper Fig. 4c).
enum class TangentGroup : std::uint8_t {
  kAxisAligned = 0,  ///< Group A: the canonical x-axis in every triangle
  kPrincipal = 1,    ///< Group B: the first principal curvature direction at SCS time
};

/// Only the first vertex_count / triangle_count entries of the arrays mean anything (Eigen's
/// vectors are not zeroed by `{}`).
struct PatchTopology {
  std::uint64_t session_id = 0;
  std::uint32_t vertex_count = 0;
  std::uint32_t triangle_count = 0;
  std::uint32_t seed_vertex = 0;  ///< the DEM's seed; its SCS coordinate is (0, 0)
  std::array<Triangle, kMaxTriangles> triangles{};
  std::array<Vec2, kMaxVertices> uv_scs{};  ///< SCS coordinates per vertex [m]
  /// Group B reference tangent per triangle: a unit 2-D direction in SCS coordinates.
  std::array<Vec2, kMaxTriangles> principal_tangent_scs{};
};

/// Only the first vertex_count entries of each array mean anything: Eigen's vectors are not
/// zeroed by `{}`, so the others (and all of them before a fill) are unspecified.
struct PatchState {
  std::uint32_t vertex_count = 0;
  std::array<Vec3, kMaxVertices> position{};  ///< robot base frame [m]
  std::array<Vec3, kMaxVertices> normal{};    ///< unit outward vertex normals, base frame
  std::array<Vec2, kMaxVertices> uv_dcs{};    ///< DCS coordinates per vertex [m]
};

/// Why a topology or a state was rejected. kOk means valid.
enum class MeshError : std::uint8_t {
  kOk = 0,
  kVertexCountOutOfRange,
  kTriangleCountOutOfRange,
  kSeedOutOfRange,
  kIndexOutOfRange,
  kRepeatedIndex,       ///< a triangle uses the same vertex twice
  kUnusedVertex,        ///< a vertex that belongs to no triangle
  kNonManifoldEdge,     ///< an edge shared by more than two triangles
  kNonFinite,           ///< NaN or Inf anywhere
  kDegenerateScs,       ///< a triangle with (near) zero area in SCS
  kFoldedScs,           ///< a triangle clockwise in SCS: the canonical mesh folds over itself
  kBadTangent,          ///< a Group B tangent that is not a unit vector
  kCountMismatch,       ///< state and topology disagree on the vertex count
  kDegeneratePhysical,  ///< a triangle with (near) zero area in physical space
  kDegenerateDcs,
  kFoldedDcs,
  kBadNormal,           ///< a vertex normal that is not a unit vector
};

[[nodiscard]] std::string_view to_string(MeshError e);

/// The outcome of a validation: the first problem found and the element it concerns.
struct Validation {
  MeshError error = MeshError::kOk;
  std::uint32_t element = 0;  ///< vertex or triangle index the error concerns
  [[nodiscard]] bool ok() const { return error == MeshError::kOk; }
};

/// Relative area threshold: a triangle is degenerate when its area is below this fraction of
/// the square of its longest edge (an equilateral triangle has 0.433).
inline constexpr double kMinRelativeArea = 1e-6;

/// Checks counts, indices, manifoldness, finiteness and SCS non-degeneracy/orientation.
/// Configuration time: allocates O(triangles) scratch, so call it off the real-time thread.
[[nodiscard]] Validation validate_topology(const PatchTopology& topology);

/// Checks a state against its (already validated) topology: counts, finiteness, unit normals,
/// non-degenerate triangles in physical space and in DCS, consistent DCS orientation.
/// Allocation-free, O(vertices + triangles). @note real-time safe
[[nodiscard]] Validation validate_state(const PatchTopology& topology, const PatchState& state);

}  // namespace imp::geo
