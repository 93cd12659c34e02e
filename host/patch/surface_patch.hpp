// The surface patch of a tracking session: chosen once from the first tracked surface, then
// flattened every frame.
//
// Selection (constructor, once per session, paper Sec. IV-A/IV-B): the seed material vertex
// (configured index, or the surface vertex nearest a configured point), the DEM on the whole
// surface, and the surface triangles with a vertex within the configured geodesic radius (so the
// patch covers that disc, rim included) — cleaned to the edge-connected, vertex-manifold piece
// around the seed. The patch keeps these triangles for the whole session (constant cardinality:
// the bijection of eq. 5–14 needs the same triangles in SCS, DCS and physical space).
//
// It builds the geo::PatchTopology:
//  - patch vertices re-indexed in the DEM's freeze order (the seed is patch vertex 0), triangles
//    in surface order with their winding kept (counter-clockwise from outside, hence
//    counter-clockwise in SCS; a triangle that comes out clockwise means a fold and is an error);
//  - SCS (u, v) = the DEM on the patch at selection time, u axis = the configured reference
//    direction projected onto the seed's tangent plane;
//  - reference tangents: Group A is implicit (SCS +u in every triangle); Group B is the direction
//    of the larger principal curvature per triangle (curvature.hpp) at selection time, mapped
//    into SCS by the triangle's physical → SCS affine map, signs made consistent between
//    neighbours by a breadth-first walk from the seed. Where the surface is (near) umbilic —
//    |k1 − k2| < umbilic_relative·max|k| + umbilic_absolute, as everywhere on a sphere — the
//    principal direction is meaningless and the triangle takes the Group A direction (1, 0).
//
// Every frame (update(), real-time safe): gathers the patch's positions and unit normals from
// the tracked surface and recomputes the DEM, giving the DCS; the result is checked with
// geo::validate_state. The DCS seed axis is carried with the material so that the DCS does not
// spin: the SCS seed axis turned by the best-fit rotation (Kabsch, centred) of the patch's
// vertices from selection time to this frame, projected onto the seed's new tangent plane.
// Anchoring to the selection-time patch, rather than projecting the previous frame's axis
// (dem::SeedAxisCarrier), neither accumulates noise nor the holonomy of the normal's path — a
// seed normal coning by 5° turns a projected axis by 2π(1 − cos 5°) = 1.4° per cycle, and a
// noisy normal makes it random-walk. The carrier remains the fallback if the fit degenerates.
//
// Frames: positions and normals in the robot base frame [m]; SCS/DCS in metres.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "host/dem/discrete_exponential_map.hpp"
#include "host/dem/mesh_adjacency.hpp"
#include "host/dem/seed_frame.hpp"
#include "host/patch/curvature.hpp"
#include "host/patch/patch_config.hpp"
#include "host/surface/triangle_mesh.hpp"
#include "shared/geometry/mesh_model.hpp"

namespace imp::host {

enum class PatchStatus : std::uint8_t {
  kOk = 0,
  kSizeMismatch,    ///< the surface arrays do not have the selection-time vertex count
  kBadNormal,       ///< a patch vertex normal that is non-finite or not unit within 1e-3
  kSeedAxisFailed,  ///< the carried seed axis is (nearly) parallel to the new seed normal
  kDemFailed,       ///< the DEM reported an error (see PatchUpdate::dem)
  kIncomplete,      ///< the DEM did not reach every patch vertex
  kInvalidState,    ///< the state fails geo::validate_state (see PatchUpdate::validation)
};

[[nodiscard]] std::string_view to_string(PatchStatus status);

/// Outcome of one update(); `vertex` is the patch vertex or triangle concerned, if any.
struct PatchUpdate {
  PatchStatus status = PatchStatus::kOk;
  dem::DemStatus dem = dem::DemStatus::kOk;
  geo::Validation validation{};
  std::uint32_t element = 0;
  [[nodiscard]] bool ok() const { return status == PatchStatus::kOk; }
};

class SurfacePatch {
 public:
  /// Selects the patch on the first tracked surface and builds its topology. Allocates.
  /// @param surface        the tracked outer surface (triangles counter-clockwise from outside)
  /// @param normals        unit outward vertex normals of `surface`
  /// @param session_id     stored in the topology
  /// @throws std::invalid_argument with a message naming the value for a bad configuration or
  ///         surface (seed out of range, non-manifold surface, patch over capacity, folded SCS,
  ///         topology failing geo::validate_topology ...).
  SurfacePatch(const TriangleMesh& surface, std::span<const Eigen::Vector3d> normals,
               const PatchConfig& config, std::uint64_t session_id);

  [[nodiscard]] const geo::PatchTopology& topology() const { return *topology_; }
  [[nodiscard]] std::size_t vertex_count() const { return surface_vertex_.size(); }
  [[nodiscard]] std::size_t triangle_count() const { return surface_triangle_.size(); }
  [[nodiscard]] std::size_t surface_vertex_count() const { return surface_vertex_count_; }
  /// Patch vertex → surface vertex index.
  [[nodiscard]] std::span<const std::int32_t> surface_vertex() const { return surface_vertex_; }
  /// Patch triangle → surface triangle index.
  [[nodiscard]] std::span<const std::int32_t> surface_triangle() const {
    return surface_triangle_;
  }
  [[nodiscard]] std::int32_t seed_surface_vertex() const { return surface_vertex_[0]; }
  /// Curvature per patch triangle at selection time.
  [[nodiscard]] std::span<const FaceCurvature> selection_curvature() const { return curvature_; }
  /// True for the patch triangles whose Group B tangent fell back to Group A (umbilic).
  [[nodiscard]] bool umbilic(std::size_t triangle) const { return umbilic_[triangle] != 0; }
  [[nodiscard]] std::size_t umbilic_count() const;
  /// The SCS seed axis (robot base frame) and the DCS seed axis of the last successful update().
  [[nodiscard]] const Eigen::Vector3d& scs_seed_axis() const { return scs_seed_axis_; }
  [[nodiscard]] const Eigen::Vector3d& seed_axis() const { return seed_axis_; }

  /// One frame: fills `state` (positions, unit normals, DCS) from the tracked surface.
  /// @param positions, normals  the whole tracked surface, indexed as at selection
  /// @note real-time safe: no allocation, no lock, no exception.
  [[nodiscard]] PatchUpdate update(std::span<const Eigen::Vector3d> positions,
                                   std::span<const Eigen::Vector3d> normals,
                                   geo::PatchState& state);

  /// Fraction of patch vertices flagged visible (non-zero) in `surface_visible` (indexed like
  /// the surface); 0 when the size does not match. Allocation-free.
  [[nodiscard]] double visible_fraction(std::span<const std::uint8_t> surface_visible) const;

 private:
  std::size_t surface_vertex_count_ = 0;
  std::vector<std::int32_t> surface_vertex_;
  std::vector<std::int32_t> surface_triangle_;
  std::vector<FaceCurvature> curvature_;
  std::vector<std::uint8_t> umbilic_;
  std::unique_ptr<geo::PatchTopology> topology_;
  dem::MeshAdjacency adjacency_;
  dem::DemWorkspace workspace_;
  dem::SeedAxisCarrier carrier_;
  Eigen::Vector3d scs_seed_axis_ = Eigen::Vector3d::UnitX();
  /// Patch vertex positions at selection time minus their centroid (for the Kabsch fit).
  std::vector<Eigen::Vector3d> scs_offset_;
  Eigen::Vector3d seed_axis_ = Eigen::Vector3d::UnitX();
};

/// How far a frame's DCS has turned about the seed against the SCS: the angle of the best-fit
/// 2-D rotation (Procrustes about the seed, where both maps have uv = 0) taking every patch
/// vertex's SCS (u, v) onto its DCS (u, v) [rad, (−π, π]]. A uniform scaling of the map (the
/// breathing object's geodesic distances) does not change it. 0 for an empty patch or
/// mismatched vertex counts. Allocation-free.
[[nodiscard]] double dcs_rotation_rad(const geo::PatchTopology& topology,
                                      const geo::PatchState& state);

}  // namespace imp::host
