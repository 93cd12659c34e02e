// The Discrete Exponential Map (Schmidt, Grimm & Wyvill 2006, "Interactive decal compositing
// with discrete exponential maps"): normal coordinates (u, v) around a seed vertex of a triangle
// mesh, i.e. an approximation of the inverse exponential (log) map of the surface at the seed.
// The paper (Sec. IV-A, V-A) uses it to flatten the patch into the Static Canonical Space (the
// first frame's map) and the Dynamic Canonical Space (every frame's map).
//
// Algorithm (Dijkstra-ordered front, upwind averaging):
//  - The seed gets (0, 0) and the tangent frame (x, n × x), x the given seed axis.
//  - Each frozen vertex r carries the seed frame transported to it by the rotation that takes
//    the seed normal n_s onto n_r (the minimal rotation; on a sphere it is exactly the parallel
//    transport along the great circle, so no error comes from the transport there).
//  - When r is frozen, every unfrozen neighbour q receives the estimate
//        u_q(r) = u_r + [ (q − r)·e1_r , (q − r)·e2_r ] · |q − r| / |P_r (q − r)|
//    (the edge vector projected onto r's tangent plane, expressed in r's transported frame and
//    rescaled to the edge length), accumulated with weight w = 1/|q − r|. Its current
//    coordinates are the weighted mean over all its frozen neighbours (the upwind average), and
//    its priority is the DEM's own distance estimate |u_q|.
//  - The vertex of smallest |u| is frozen next, until that distance exceeds the radius.
//
// Units: metres; positions and normals in any one Cartesian frame (the robot base frame in the
// pipeline). The map is orientation-preserving: a triangle counter-clockwise seen from the side
// its normals point to is counter-clockwise in (u, v).
//
// Model/workspace split: MeshAdjacency (the topology's CSR, built once) + DemWorkspace (sized
// once for a vertex count); compute_dem() then allocates nothing, takes no lock and throws
// nothing.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "host/dem/mesh_adjacency.hpp"

namespace imp::dem {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

enum class DemStatus : std::uint8_t {
  kOk = 0,
  kSizeMismatch,     ///< positions/normals/workspace sizes differ from the adjacency's
  kSeedOutOfRange,   ///< the seed vertex index is not a vertex of the mesh
  kNonFiniteInput,   ///< a NaN/Inf position or normal (see DemWorkspace::failed_vertex())
  kBadNormal,        ///< a normal whose length is not 1 within 1e-3 (see failed_vertex())
  kBadSeedAxis,      ///< the seed axis is (nearly) parallel to the seed normal, or not finite
  kBadRadius,        ///< the radius is not positive (NaN included); +inf is allowed
  kOppositeNormals,  ///< a vertex normal (nearly) opposite to the seed normal: no transport
};

[[nodiscard]] std::string_view to_string(DemStatus status);

/// Where the map starts.
struct DemSeed {
  std::uint32_t vertex = 0;
  /// Direction of the map's u axis at the seed. It is projected onto the seed's tangent plane
  /// and normalised; it must not be within ~6° of the seed normal (|projection| ≥ 0.1).
  Vec3 x_axis = Vec3::UnitX();
};

/// Scratch and results of compute_dem(), sized once for a vertex count.
class DemWorkspace {
 public:
  DemWorkspace() = default;
  /// Allocates every array for `vertex_count` vertices.
  explicit DemWorkspace(std::size_t vertex_count);

  [[nodiscard]] std::size_t vertex_count() const { return uv_.size(); }

  // ---- results of the last successful compute_dem() ----
  /// (u, v) per vertex [m]; NaN for vertices not reached within the radius.
  [[nodiscard]] std::span<const Vec2> uv() const { return uv_; }
  [[nodiscard]] bool reached(std::size_t v) const {
    return stamp_[v] == generation_ && state_[v] == kFrozen;
  }
  /// Vertices in the order they were frozen; the seed first. Its size is the reached count.
  [[nodiscard]] std::span<const std::int32_t> order() const {
    return {order_.data(), reached_count_};
  }
  [[nodiscard]] std::size_t reached_count() const { return reached_count_; }
  /// The DEM's geodesic distance estimate |u| of a reached vertex [m]; +inf if not reached.
  [[nodiscard]] double distance(std::size_t v) const {
    return reached(v) ? uv_[v].norm() : std::numeric_limits<double>::infinity();
  }
  /// The transported tangent frame (e1, e2) of a reached vertex, in the input frame.
  [[nodiscard]] const Vec3& frame_u(std::size_t v) const { return e1_[v]; }
  [[nodiscard]] const Vec3& frame_v(std::size_t v) const { return e2_[v]; }
  /// The vertex that made the last call fail with kNonFiniteInput, kBadNormal or
  /// kOppositeNormals.
  [[nodiscard]] std::uint32_t failed_vertex() const { return failed_vertex_; }

 private:
  friend DemStatus compute_dem(const MeshAdjacency&, std::span<const Vec3>, std::span<const Vec3>,
                               const DemSeed&, double, DemWorkspace&);
  static constexpr std::uint8_t kOpen = 0;    ///< touched, not yet in the heap
  static constexpr std::uint8_t kQueued = 1;  ///< in the heap
  static constexpr std::uint8_t kFrozen = 2;  ///< final

  void begin_call();
  void heap_push(std::int32_t v);
  void heap_update(std::int32_t v);
  std::int32_t heap_pop();
  void sift_up(std::size_t i);
  void sift_down(std::size_t i);

  // Per vertex; valid for a vertex only when stamp_[v] == generation_.
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint8_t> state_;
  std::vector<Vec2> uv_;      ///< final coordinates (frozen) or NaN
  std::vector<Vec2> sum_wu_;  ///< Σ w·u_q(r) over frozen neighbours r
  std::vector<double> sum_w_;
  std::vector<double> key_;  ///< |Σ w·u / Σ w|
  std::vector<Vec3> e1_;
  std::vector<Vec3> e2_;
  std::vector<std::int32_t> heap_pos_;  ///< index in heap_, −1 when not queued
  std::vector<std::int32_t> heap_;
  std::size_t heap_size_ = 0;
  std::vector<std::int32_t> order_;
  std::size_t reached_count_ = 0;
  std::uint32_t generation_ = 0;
  std::uint32_t failed_vertex_ = 0;
};

/// Computes the DEM around `seed` out to geodesic (DEM-estimated) distance `radius_m`
/// (std::numeric_limits<double>::infinity() reaches the whole connected component).
/// Results are in `workspace`.
/// @pre positions and normals have adjacency.vertex_count() entries; normals are unit and point
///      to the side from which the triangles are counter-clockwise.
/// @note real-time safe: no allocation, no lock, no exception; O(E log V) for the reached part.
[[nodiscard]] DemStatus compute_dem(const MeshAdjacency& adjacency, std::span<const Vec3> positions,
                                    std::span<const Vec3> normals, const DemSeed& seed,
                                    double radius_m, DemWorkspace& workspace);

/// Applies the minimal rotation taking unit vector `from` onto unit vector `to` to `v`.
/// @pre from·to > −1 (not opposite). Allocation-free.
[[nodiscard]] Vec3 rotate_between(const Vec3& from, const Vec3& to, const Vec3& v);

}  // namespace imp::dem
