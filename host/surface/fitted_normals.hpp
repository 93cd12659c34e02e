// Vertex normals from a least-squares quadric over each vertex's k-ring neighbourhood.
//
// A face normal sees two neighbours one edge away, so a vertex's position noise σ tilts it by
// about σ/h (h the edge length); the angle-weighted normal averages only the one ring's faces.
// Fitting the height field z = a + b x + c y + d x² + e xy + f y² over the k ring (k = 2 reaches
// about two edges in every direction), in the tangent frame of the initial normal, takes the
// normal from the slope (b, c) at the vertex: the baseline is k times longer and every neighbour
// counts, while the quadratic terms absorb the curvature, so a smooth surface keeps its normal
// to second order (Meek & Walton 2000 compare such estimators).
//
// Set up once per topology (it builds the k rings); compute() then costs O(vertices · ring size).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace imp::host {

class FittedNormals {
 public:
  /// The k rings (`rings` ≥ 1) of every vertex of the triangles' mesh; `vertex_count` vertices.
  /// @throws std::invalid_argument on rings < 1 or a triangle index out of range.
  FittedNormals(std::size_t vertex_count, std::span<const std::array<int, 3>> triangles,
                int rings);

  /// One unit normal per vertex into `out`, on the side of `initial` (e.g. the angle-weighted
  /// normals, which also give each fit its frame). A vertex with fewer than 6 neighbours, or
  /// whose fit is ill-conditioned (its neighbours nearly on a line), keeps its initial normal.
  /// Returns how many vertices kept it. `out` may be `initial` (only a vertex's own initial
  /// normal enters its fit).
  /// @pre positions, initial and out have vertex_count() elements; initial normals are unit.
  std::size_t compute(std::span<const Eigen::Vector3d> positions,
                      std::span<const Eigen::Vector3d> initial,
                      std::span<Eigen::Vector3d> out) const;
  /// The same for the listed vertices only (e.g. a patch's); the other entries of `out` are left
  /// as they are. @pre every listed index is below vertex_count().
  std::size_t compute(std::span<const Eigen::Vector3d> positions,
                      std::span<const Eigen::Vector3d> initial, std::span<Eigen::Vector3d> out,
                      std::span<const std::int32_t> vertices) const;

  [[nodiscard]] std::size_t vertex_count() const { return offsets_.size() - 1; }
  [[nodiscard]] int rings() const { return rings_; }
  /// The k ring of vertex v (without v itself).
  [[nodiscard]] std::span<const std::uint32_t> neighbours(std::size_t v) const {
    return {neighbours_.data() + offsets_[v], neighbours_.data() + offsets_[v + 1]};
  }

 private:
  /// Fits vertex v into out[v]; false when it keeps initial[v].
  bool fit(std::size_t v, std::span<const Eigen::Vector3d> positions,
           std::span<const Eigen::Vector3d> initial, std::span<Eigen::Vector3d> out) const;

  int rings_;
  std::vector<std::uint32_t> offsets_;     // CSR: neighbours of v in [offsets_[v], offsets_[v+1])
  std::vector<std::uint32_t> neighbours_;
};

}  // namespace imp::host
