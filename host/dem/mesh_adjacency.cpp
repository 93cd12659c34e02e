#include "host/dem/mesh_adjacency.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace imp::dem {

MeshAdjacency::MeshAdjacency(std::size_t vertex_count,
                             std::span<const std::array<int, 3>> triangles) {
  if (vertex_count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw std::invalid_argument("mesh adjacency: too many vertices (" +
                                std::to_string(vertex_count) + ")");
  }
  // Directed edges (both directions of every triangle edge), sorted and made unique.
  std::vector<std::pair<std::int32_t, std::int32_t>> edges;
  edges.reserve(6 * triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (std::size_t k = 0; k < 3; ++k) {
      const int a = triangles[t][k];
      const int b = triangles[t][(k + 1) % 3];
      for (const int v : {a, b}) {
        if (v < 0 || static_cast<std::size_t>(v) >= vertex_count) {
          throw std::invalid_argument("mesh adjacency: triangle " + std::to_string(t) +
                                      " has vertex index " + std::to_string(v) + " outside [0, " +
                                      std::to_string(vertex_count) + ")");
        }
      }
      if (a == b) continue;
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  offsets_.assign(vertex_count + 1, 0);
  for (const auto& e : edges)
    ++offsets_[static_cast<std::size_t>(e.first) + 1];
  for (std::size_t v = 0; v < vertex_count; ++v)
    offsets_[v + 1] += offsets_[v];
  neighbours_.resize(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i)
    neighbours_[i] = edges[i].second;
}

}  // namespace imp::dem
