#include "host/surface/fitted_normals.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "host/dem/mesh_adjacency.hpp"

namespace imp::host {

FittedNormals::FittedNormals(std::size_t vertex_count,
                             std::span<const std::array<int, 3>> triangles, int rings)
    : rings_(rings) {
  if (rings < 1) throw std::invalid_argument("fitted normals: rings must be at least 1");
  // The one ring (dem::MeshAdjacency checks the indices), then the k ring of each vertex by a
  // breadth-first walk of k steps.
  const dem::MeshAdjacency adjacent(vertex_count, triangles);
  offsets_.assign(vertex_count + 1, 0);
  std::vector<int> seen(vertex_count, -1);
  std::vector<std::uint32_t> frontier, next;
  for (std::size_t v = 0; v < vertex_count; ++v) {
    seen[v] = static_cast<int>(v);
    frontier.assign(1, static_cast<std::uint32_t>(v));
    for (int step = 0; step < rings && !frontier.empty(); ++step) {
      next.clear();
      for (const std::uint32_t u : frontier) {
        for (const std::int32_t neighbour : adjacent.neighbours(u)) {
          const auto w = static_cast<std::uint32_t>(neighbour);
          if (seen[w] == static_cast<int>(v)) continue;
          seen[w] = static_cast<int>(v);
          next.push_back(w);
          neighbours_.push_back(w);
        }
      }
      frontier.swap(next);
    }
    offsets_[v + 1] = static_cast<std::uint32_t>(neighbours_.size());
  }
}

std::size_t FittedNormals::compute(std::span<const Eigen::Vector3d> positions,
                                   std::span<const Eigen::Vector3d> initial,
                                   std::span<Eigen::Vector3d> out) const {
  std::size_t kept = 0;
  for (std::size_t v = 0; v < vertex_count(); ++v) kept += fit(v, positions, initial, out) ? 0 : 1;
  return kept;
}

std::size_t FittedNormals::compute(std::span<const Eigen::Vector3d> positions,
                                   std::span<const Eigen::Vector3d> initial,
                                   std::span<Eigen::Vector3d> out,
                                   std::span<const std::int32_t> vertices) const {
  std::size_t kept = 0;
  for (const std::int32_t v : vertices) {
    kept += fit(static_cast<std::size_t>(v), positions, initial, out) ? 0 : 1;
  }
  return kept;
}

bool FittedNormals::fit(std::size_t v, std::span<const Eigen::Vector3d> positions,
                        std::span<const Eigen::Vector3d> initial,
                        std::span<Eigen::Vector3d> out) const {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  const Eigen::Vector3d n = initial[v];
  const auto keep = [&] {
    out[v] = n;
    return false;
  };
  const std::span<const std::uint32_t> ring = neighbours(v);
  if (ring.size() < 6) return keep();
  // Tangent frame (t1, t2, n) of the initial normal.
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = n.cross(helper).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  // Normal equations of z = a + b x + c y + d x² + e xy + f y², coordinates scaled by the
  // ring's extent so that the matrix is well-conditioned whatever the mesh's size.
  double extent = 0.0;
  for (const std::uint32_t w : ring) extent = std::max(extent, (positions[w] - positions[v]).norm());
  if (!(extent > 0.0) || !std::isfinite(extent)) return keep();
  const double s = 1.0 / extent;
  Mat6 A = Mat6::Zero();
  Vec6 rhs = Vec6::Zero();
  const auto add = [&](const Eigen::Vector3d& d) {
    const double x = d.dot(t1) * s;
    const double y = d.dot(t2) * s;
    const double z = d.dot(n) * s;
    const Vec6 phi(1.0, x, y, x * x, x * y, y * y);
    A.selfadjointView<Eigen::Lower>().rankUpdate(phi);
    rhs += z * phi;
  };
  add(Eigen::Vector3d::Zero());
  for (const std::uint32_t w : ring) add(positions[w] - positions[v]);
  const Mat6 full = A.selfadjointView<Eigen::Lower>();
  const Eigen::LDLT<Mat6> ldlt(full);
  const Vec6 diag = ldlt.vectorD();
  // Ill-conditioned (neighbours nearly on a line) or a failed factorisation: keep n.
  if (ldlt.info() != Eigen::Success || !(diag.minCoeff() > 1e-9 * diag.maxCoeff())) return keep();
  const Vec6 c = ldlt.solve(rhs);
  // The slope (b, c) of the fitted surface at the vertex, (x, y) = (0, 0); slopes do not change
  // with the common scale of the coordinates.
  const Eigen::Vector3d fitted = (n - c[1] * t1 - c[2] * t2).normalized();
  if (!fitted.allFinite() || fitted.dot(n) <= 0.0) return keep();
  out[v] = fitted;
  return true;
}

}  // namespace imp::host
