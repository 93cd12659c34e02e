#include "host/surface/mesh_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace imp::host {
namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

/// One directed edge of a triangle: from corner k to corner k+1.
struct HalfEdge {
  int lo = 0;  ///< smaller vertex index
  int hi = 0;  ///< larger vertex index
  int triangle = 0;
  bool forward = false;  ///< true when the triangle traverses it lo → hi
};

std::string edge_name(int a, int b) {
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

}  // namespace

void check_surface_mesh(const TriangleMesh& mesh, const MeshSource& source,
                        const SurfaceCheckOptions& options) {
  const auto& tris = mesh.triangles;
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nt = static_cast<int>(tris.size());
  if (nt == 0) throw SurfaceMeshError(source.name() + ": the mesh has no faces");

  // Indices and degenerate faces.
  for (int t = 0; t < nt; ++t) {
    const auto& f = tris[static_cast<std::size_t>(t)];
    for (const int v : f) {
      if (v < 0 || v >= nv) {
        throw SurfaceMeshError(source.where_triangle(t) + ": vertex index " + std::to_string(v) +
                               " is out of range [0, " + std::to_string(nv) + ")");
      }
    }
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      throw SurfaceMeshError(source.where_triangle(t) +
                             ": degenerate face: it uses a vertex twice (" + std::to_string(f[0]) +
                             ", " + std::to_string(f[1]) + ", " + std::to_string(f[2]) + ")");
    }
    const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(f[0])];
    const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(f[1])];
    const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(f[2])];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if (!(area > options.min_relative_area * longest2)) {
      throw SurfaceMeshError(source.where_triangle(t) +
                             ": degenerate face: zero or near-zero area (" + std::to_string(area) +
                             " for a longest edge of " + std::to_string(std::sqrt(longest2)) + ")");
    }
  }

  // Edges: manifoldness and orientation.
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(3 * tris.size());
  for (int t = 0; t < nt; ++t) {
    const auto& f = tris[static_cast<std::size_t>(t)];
    for (int k = 0; k < 3; ++k) {
      const int a = f[static_cast<std::size_t>(k)];
      const int b = f[static_cast<std::size_t>((k + 1) % 3)];
      half_edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
    }
  }
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.triangle < y.triangle);
  });
  // Corners (3t + k) that meet across an interior edge belong to the same fan of their vertex.
  UnionFind fans(3 * tris.size());
  UnionFind pieces(static_cast<std::size_t>(nv));
  auto corner_of = [&](int t, int v) {
    const auto& f = tris[static_cast<std::size_t>(t)];
    const int k = f[0] == v ? 0 : (f[1] == v ? 1 : 2);
    return static_cast<std::size_t>(3 * t + k);
  };
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i;
    while (j < half_edges.size() && half_edges[j].lo == half_edges[i].lo &&
           half_edges[j].hi == half_edges[i].hi) {
      ++j;
    }
    const auto& e = half_edges[i];
    pieces.unite(static_cast<std::size_t>(e.lo), static_cast<std::size_t>(e.hi));
    if (j - i > 2) {
      std::string faces;
      for (std::size_t k = i; k < j; ++k) {
        faces += (k > i ? "; " : "") + source.where_triangle(half_edges[k].triangle);
      }
      throw SurfaceMeshError(source.where_triangle(e.triangle) + ": non-manifold edge " +
                             edge_name(e.lo, e.hi) + " is shared by " + std::to_string(j - i) +
                             " faces: " + faces);
    }
    if (j - i == 2) {
      const auto& e2 = half_edges[i + 1];
      if (e.forward == e2.forward) {
        throw SurfaceMeshError(
            source.where_triangle(e2.triangle) + ": inconsistent orientation: edge " +
            edge_name(e.lo, e.hi) + " is traversed in the same direction by this face and by " +
            source.where_triangle(e.triangle) + " (neighbouring faces must wind the same way)");
      }
      fans.unite(corner_of(e.triangle, e.lo), corner_of(e2.triangle, e.lo));
      fans.unite(corner_of(e.triangle, e.hi), corner_of(e2.triangle, e.hi));
    }
    i = j;
  }

  // Vertices: the corners around each vertex must form a single fan.
  std::vector<std::int64_t> fan_of(static_cast<std::size_t>(nv), -1);
  for (int t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = tris[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)];
      const auto root = static_cast<std::int64_t>(fans.find(static_cast<std::size_t>(3 * t + k)));
      auto& seen = fan_of[static_cast<std::size_t>(v)];
      if (seen < 0) {
        seen = root;
      } else if (seen != root) {
        throw SurfaceMeshError(source.where_vertex(v) +
                               ": non-manifold vertex: its faces form more than one fan (e.g. " +
                               source.where_triangle(static_cast<int>(seen / 3)) + " and " +
                               source.where_triangle(t) + " meet only at this vertex)");
      }
    }
  }

  if (options.require_connected) {
    std::int64_t first_root = -1;
    for (int v = 0; v < nv; ++v) {
      if (fan_of[static_cast<std::size_t>(v)] < 0) continue;  // belongs to no face
      const auto root = static_cast<std::int64_t>(pieces.find(static_cast<std::size_t>(v)));
      if (first_root < 0) {
        first_root = root;
      } else if (root != first_root) {
        std::size_t components = 0;
        std::vector<char> counted(static_cast<std::size_t>(nv), 0);
        for (int w = 0; w < nv; ++w) {
          if (fan_of[static_cast<std::size_t>(w)] < 0) continue;
          const auto r = pieces.find(static_cast<std::size_t>(w));
          if (!counted[r]) {
            counted[r] = 1;
            ++components;
          }
        }
        throw SurfaceMeshError(source.name() + ": the surface is not connected: it has " +
                               std::to_string(components) + " separate pieces (" +
                               source.where_vertex(v) + " is not connected to " +
                               source.where_vertex(static_cast<int>(first_root)) + ")");
      }
    }
  }
}

}  // namespace imp::host
