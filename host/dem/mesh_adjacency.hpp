// Vertex adjacency of a triangle mesh in compressed sparse row form, built once per topology.
//
// The DEM walks the one-ring of each vertex it freezes; keeping the neighbours of all vertices in
// one contiguous array (offsets + indices) makes that walk cache-friendly and the per-call work
// free of allocation.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace imp::dem {

class MeshAdjacency {
 public:
  MeshAdjacency() = default;

  /// Builds the neighbour lists of `vertex_count` vertices from the triangles' edges (each
  /// undirected edge once per endpoint, sorted by neighbour index). Allocates.
  /// @throws std::invalid_argument when a triangle has an index outside [0, vertex_count).
  MeshAdjacency(std::size_t vertex_count, std::span<const std::array<int, 3>> triangles);

  [[nodiscard]] std::size_t vertex_count() const {
    return offsets_.empty() ? 0 : offsets_.size() - 1;
  }
  /// Number of undirected edges.
  [[nodiscard]] std::size_t edge_count() const { return neighbours_.size() / 2; }

  /// The vertices sharing an edge with `v`. @pre v < vertex_count()
  [[nodiscard]] std::span<const std::int32_t> neighbours(std::size_t v) const {
    return {neighbours_.data() + offsets_[v], neighbours_.data() + offsets_[v + 1]};
  }

 private:
  std::vector<std::int32_t> offsets_;  ///< vertex_count + 1 entries
  std::vector<std::int32_t> neighbours_;
};

}  // namespace imp::dem
