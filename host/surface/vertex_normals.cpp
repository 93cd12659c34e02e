#include "host/surface/vertex_normals.hpp"

#include <cassert>
#include <cmath>

#include <Eigen/Geometry>

namespace imp::host {

void compute_vertex_normals(std::span<const Eigen::Vector3d> positions,
                            std::span<const std::array<int, 3>> triangles,
                            std::span<Eigen::Vector3d> normals) {
  assert(normals.size() == positions.size());
  for (auto& n : normals)
    n.setZero();
  for (const auto& t : triangles) {
    const Eigen::Vector3d& a = positions[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = positions[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = positions[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d face = (b - a).cross(c - a);
    const double norm = face.norm();
    if (!(norm > 0.0)) continue;
    const Eigen::Vector3d unit = face / norm;
    const std::array<Eigen::Vector3d, 3> p{a, b, c};
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d e1 = p[(k + 1) % 3] - p[k];
      const Eigen::Vector3d e2 = p[(k + 2) % 3] - p[k];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      normals[static_cast<std::size_t>(t[k])] += angle * unit;
    }
  }
  for (auto& n : normals) {
    const double norm = n.norm();
    if (norm > 0.0) n /= norm;
  }
}

void compute_vertex_normals(const TriangleMesh& mesh, std::span<Eigen::Vector3d> normals) {
  compute_vertex_normals(mesh.vertices, mesh.triangles, normals);
}

}  // namespace imp::host
