#include "host/mesh/hemisphere_mesher.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "host/mesh/freudenthal.hpp"

namespace imp::host {
namespace {

enum class NodeKind : std::uint8_t { kInterior, kBase, kSphere, kPinned };

/// Radius ratio of a tet (see TetQuality); negative for an inverted one.
double radius_ratio(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                    const Eigen::Vector3d& p3) {
  const Eigen::Vector3d a = p1 - p0;
  const Eigen::Vector3d b = p2 - p0;
  const Eigen::Vector3d c = p3 - p0;
  const double det = a.dot(b.cross(c));
  if (det <= 0.0) return -1.0;
  const double area = b.cross(c).norm() + c.cross(a).norm() + a.cross(b).norm() +
                      (p2 - p1).cross(p3 - p1).norm();  // twice the total area
  const double r_in = det / area;                       // 3V / A with V = det/6, A = area/2
  const double r_circ =
      (a.squaredNorm() * b.cross(c) + b.squaredNorm() * c.cross(a) + c.squaredNorm() * a.cross(b))
          .norm() /
      (2.0 * det);
  return 3.0 * r_in / r_circ;
}

struct Smoother {
  TetMesh& mesh;
  std::vector<NodeKind> kind;
  std::vector<std::vector<int>> node_tets;
  std::vector<std::vector<int>> neighbours;

  double worst_around(std::size_t node) const {
    double worst = 2.0;
    for (int t : node_tets[node]) {
      const Tet& tet = mesh.tets[static_cast<std::size_t>(t)];
      worst = std::min(worst, radius_ratio(mesh.nodes[static_cast<std::size_t>(tet[0])],
                                           mesh.nodes[static_cast<std::size_t>(tet[1])],
                                           mesh.nodes[static_cast<std::size_t>(tet[2])],
                                           mesh.nodes[static_cast<std::size_t>(tet[3])]));
    }
    return worst;
  }

  void sweep() {
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
      if (kind[i] == NodeKind::kPinned) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (int j : neighbours[i]) {
        const auto ju = static_cast<std::size_t>(j);
        // Boundary nodes are averaged over boundary neighbours of the same surface only.
        if (kind[i] == NodeKind::kSphere && kind[ju] != NodeKind::kSphere &&
            kind[ju] != NodeKind::kPinned) {
          continue;
        }
        if (kind[i] == NodeKind::kBase && std::abs(mesh.nodes[ju].z()) > 1e-12) continue;
        sum += mesh.nodes[ju];
        ++count;
      }
      if (count == 0) continue;
      Eigen::Vector3d target = sum / count;
      if (kind[i] == NodeKind::kSphere) {
        if (target.z() <= 1e-9) continue;
        target.normalize();
      } else if (kind[i] == NodeKind::kBase) {
        target.z() = 0.0;
        if (target.norm() >= 1.0) continue;
      }
      const Eigen::Vector3d old = mesh.nodes[i];
      const double before = worst_around(i);
      mesh.nodes[i] = target;
      if (worst_around(i) < before) mesh.nodes[i] = old;
    }
  }
};

}  // namespace

int hemisphere_layers(const HemisphereSpec& spec) {
  if (!(spec.radius_m > 0.0) || !std::isfinite(spec.radius_m) || !(spec.edge_length_m > 0.0) ||
      !std::isfinite(spec.edge_length_m)) {
    throw std::invalid_argument("hemisphere mesher: radius (" + std::to_string(spec.radius_m) +
                                " m) and edge length (" + std::to_string(spec.edge_length_m) +
                                " m) must be positive and finite");
  }
  const double n = std::round(kMeanEdgePerLayer * spec.radius_m / spec.edge_length_m);
  if (n > 64.0) {
    throw std::invalid_argument("hemisphere mesher: radius / edge length = " +
                                std::to_string(spec.radius_m / spec.edge_length_m) +
                                " needs more than 64 layers");
  }
  return std::max(1, static_cast<int>(n));
}

TetMesh mesh_solid_hemisphere(const HemisphereSpec& spec) {
  const int n = hemisphere_layers(spec);
  if (spec.smoothing_sweeps < 0) {
    throw std::invalid_argument("hemisphere mesher: smoothing_sweeps must be >= 0");
  }
  const auto corner = detail::freudenthal_corner_simplex(n);
  const int side = 2 * n + 1;
  std::vector<int> index_of(static_cast<std::size_t>(side * side * (n + 1)), -1);
  TetMesh mesh;
  std::vector<NodeKind> kind;
  const auto node = [&](int i, int j, int k) {
    const auto key = static_cast<std::size_t>(((i + n) * side + (j + n)) * (n + 1) + k);
    if (index_of[key] < 0) {
      index_of[key] = static_cast<int>(mesh.nodes.size());
      const Eigen::Vector3d q(i, j, k);
      const double l1 = std::abs(q.x()) + std::abs(q.y()) + std::abs(q.z());
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      if (l1 > 0.0) p = q * (l1 / q.norm()) / n;  // L1 sphere of radius l1/n → Euclidean
      mesh.nodes.push_back(p);
      const bool on_sphere = (l1 == n);
      const bool on_base = (k == 0);
      NodeKind kd = NodeKind::kInterior;
      if (on_sphere && on_base) {
        kd = NodeKind::kPinned;  // the rim keeps its circle
      } else if (on_sphere) {
        kd = (i == 0 && j == 0) ? NodeKind::kPinned : NodeKind::kSphere;  // the pole stays
      } else if (on_base) {
        kd = NodeKind::kBase;
      }
      kind.push_back(kd);
      mesh.fixed.push_back(on_base ? 1 : 0);
    }
    return index_of[key];
  };
  for (int sx : {1, -1}) {
    for (int sy : {1, -1}) {
      for (const auto& lt : corner) {
        Tet t;
        for (std::size_t v = 0; v < 4; ++v)
          t[v] = node(sx * lt[v][0], sy * lt[v][1], lt[v][2]);
        if (signed_volume(mesh.nodes[static_cast<std::size_t>(t[0])],
                          mesh.nodes[static_cast<std::size_t>(t[1])],
                          mesh.nodes[static_cast<std::size_t>(t[2])],
                          mesh.nodes[static_cast<std::size_t>(t[3])]) < 0.0) {
          std::swap(t[2], t[3]);
        }
        mesh.tets.push_back(t);
      }
    }
  }
  if (spec.smoothing_sweeps > 0) {
    Smoother s{mesh, kind, {}, {}};
    s.node_tets.resize(mesh.nodes.size());
    s.neighbours.resize(mesh.nodes.size());
    for (std::size_t t = 0; t < mesh.tets.size(); ++t) {
      for (int a : mesh.tets[t]) {
        s.node_tets[static_cast<std::size_t>(a)].push_back(static_cast<int>(t));
        for (int b : mesh.tets[t]) {
          if (a != b) s.neighbours[static_cast<std::size_t>(a)].push_back(b);
        }
      }
    }
    for (auto& nb : s.neighbours) {
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    }
    for (int k = 0; k < spec.smoothing_sweeps; ++k)
      s.sweep();
  }
  for (auto& p : mesh.nodes)
    p = spec.centre_m + spec.radius_m * p;
  return mesh;
}

std::size_t hemisphere_pole_node(const TetMesh& mesh, const HemisphereSpec& spec) {
  const Eigen::Vector3d pole = spec.centre_m + Eigen::Vector3d(0.0, 0.0, spec.radius_m);
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
    const double d = (mesh.nodes[i] - pole).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

}  // namespace imp::host
