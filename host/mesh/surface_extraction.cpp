#include "host/mesh/surface_extraction.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace imp::host {

SurfaceMesh extract_surface(const TetMesh& mesh, const SurfaceOptions& options) {
  // Faces opposite each corner, counter-clockwise seen from outside a positive tet.
  static constexpr std::array<std::array<std::size_t, 3>, 4> kFaces{
      {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
  struct Face {
    std::array<int, 3> key;  // sorted node indices
    std::array<int, 3> oriented;
  };
  std::vector<Face> faces;
  faces.reserve(mesh.tets.size() * 4);
  for (const Tet& t : mesh.tets) {
    for (const auto& f : kFaces) {
      Face face{{t[f[0]], t[f[1]], t[f[2]]}, {t[f[0]], t[f[1]], t[f[2]]}};
      std::sort(face.key.begin(), face.key.end());
      faces.push_back(face);
    }
  }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.key < b.key; });
  SurfaceMesh s;
  const bool has_fixed = mesh.fixed.size() == mesh.nodes.size();
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].key == faces[i].key)
      ++j;
    if (j - i > 2) {
      throw std::invalid_argument("extract_surface: face (" + std::to_string(faces[i].key[0]) +
                                  ", " + std::to_string(faces[i].key[1]) + ", " +
                                  std::to_string(faces[i].key[2]) + ") is shared by " +
                                  std::to_string(j - i) + " tetrahedra");
    }
    if (j - i == 1) {
      const auto& k = faces[i].key;
      const bool base = has_fixed && mesh.fixed[static_cast<std::size_t>(k[0])] != 0 &&
                        mesh.fixed[static_cast<std::size_t>(k[1])] != 0 &&
                        mesh.fixed[static_cast<std::size_t>(k[2])] != 0;
      if (!(options.exclude_fixed_base && base)) s.triangles.push_back(faces[i].oriented);
    }
    i = j;
  }
  s.node_to_vertex.assign(mesh.nodes.size(), -1);
  for (const auto& tri : s.triangles) {
    for (int v : tri)
      s.node_to_vertex[static_cast<std::size_t>(v)] = 0;
  }
  for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
    if (s.node_to_vertex[n] == 0) {
      s.node_to_vertex[n] = static_cast<int>(s.vertex_nodes.size());
      s.vertex_nodes.push_back(static_cast<int>(n));
    }
  }
  return s;
}

void compute_vertex_normals(std::span<const Eigen::Vector3d> node_positions,
                            const SurfaceMesh& surface, std::span<Eigen::Vector3d> normals) {
  for (int n : surface.vertex_nodes)
    normals[static_cast<std::size_t>(n)].setZero();
  for (const auto& t : surface.triangles) {
    const auto a = static_cast<std::size_t>(t[0]);
    const auto b = static_cast<std::size_t>(t[1]);
    const auto c = static_cast<std::size_t>(t[2]);
    // |cross| is twice the area: summing raw cross products weights by area.
    const Eigen::Vector3d w =
        (node_positions[b] - node_positions[a]).cross(node_positions[c] - node_positions[a]);
    normals[a] += w;
    normals[b] += w;
    normals[c] += w;
  }
  for (int n : surface.vertex_nodes) {
    Eigen::Vector3d& v = normals[static_cast<std::size_t>(n)];
    const double len = v.norm();
    if (len > 0.0) {
      v /= len;
    } else {
      v.setZero();
    }
  }
}

TriangleMesh to_triangle_mesh(std::span<const Eigen::Vector3d> node_positions,
                              const SurfaceMesh& surface) {
  TriangleMesh out;
  out.vertices.reserve(surface.vertex_nodes.size());
  for (int n : surface.vertex_nodes)
    out.vertices.push_back(node_positions[static_cast<std::size_t>(n)]);
  out.triangles.reserve(surface.triangles.size());
  for (const auto& t : surface.triangles) {
    out.triangles.push_back({surface.node_to_vertex[static_cast<std::size_t>(t[0])],
                             surface.node_to_vertex[static_cast<std::size_t>(t[1])],
                             surface.node_to_vertex[static_cast<std::size_t>(t[2])]});
  }
  return out;
}

}  // namespace imp::host
