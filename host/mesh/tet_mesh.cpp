#include "host/mesh/tet_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Geometry>

namespace imp::host {

std::size_t TetMesh::fixed_count() const {
  return static_cast<std::size_t>(
      std::count_if(fixed.begin(), fixed.end(), [](std::uint8_t f) { return f != 0; }));
}

namespace {
std::string located(const std::string& file, int line, const std::string& message) {
  std::ostringstream os;
  os << file << ':' << line << ": " << message;
  return os.str();
}

const char* describe(TetProblem p) {
  switch (p) {
    case TetProblem::kOk:
      return "ok";
    case TetProblem::kNoTets:
      return "the mesh has no tetrahedra";
    case TetProblem::kIndexOutOfRange:
      return "a node index is out of range";
    case TetProblem::kRepeatedIndex:
      return "a node is used twice";
    case TetProblem::kNonFiniteNode:
      return "a node coordinate is not finite";
    case TetProblem::kInverted:
      return "the tetrahedron is inverted (negative volume)";
    case TetProblem::kDegenerate:
      return "the tetrahedron is degenerate (near-zero volume)";
    case TetProblem::kFixedSizeMismatch:
      return "fixed flags and nodes differ in count";
  }
  return "unknown problem";
}

double longest_edge(const std::array<Eigen::Vector3d, 4>& p) {
  double l = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = i + 1; j < 4; ++j)
      l = std::max(l, (p[i] - p[j]).norm());
  }
  return l;
}
}  // namespace

MeshFileError::MeshFileError(std::string file, int line, const std::string& message)
    : std::runtime_error(located(file, line, message)), file_(std::move(file)), line_(line) {}

double signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

double signed_volume(const TetMesh& mesh, std::size_t tet) {
  const Tet& t = mesh.tets[tet];
  return signed_volume(
      mesh.nodes[static_cast<std::size_t>(t[0])], mesh.nodes[static_cast<std::size_t>(t[1])],
      mesh.nodes[static_cast<std::size_t>(t[2])], mesh.nodes[static_cast<std::size_t>(t[3])]);
}

TetProblem check_tet(const TetMesh& mesh, std::size_t i) {
  const Tet& t = mesh.tets[i];
  const auto n = static_cast<int>(mesh.nodes.size());
  for (int k = 0; k < 4; ++k) {
    if (t[static_cast<std::size_t>(k)] < 0 || t[static_cast<std::size_t>(k)] >= n) {
      return TetProblem::kIndexOutOfRange;
    }
    for (int m = 0; m < k; ++m) {
      if (t[static_cast<std::size_t>(k)] == t[static_cast<std::size_t>(m)]) {
        return TetProblem::kRepeatedIndex;
      }
    }
  }
  std::array<Eigen::Vector3d, 4> p;
  for (std::size_t k = 0; k < 4; ++k) {
    p[k] = mesh.nodes[static_cast<std::size_t>(t[k])];
    if (!p[k].allFinite()) return TetProblem::kNonFiniteNode;
  }
  const double v = signed_volume(p[0], p[1], p[2], p[3]);
  const double l = longest_edge(p);
  const double v_regular = l * l * l / (6.0 * std::sqrt(2.0));
  if (std::abs(v) <= kDegenerateRatio * v_regular) return TetProblem::kDegenerate;
  if (v < 0.0) return TetProblem::kInverted;
  return TetProblem::kOk;
}

void validate(const TetMesh& mesh, std::string_view name) {
  if (mesh.fixed.size() != mesh.nodes.size()) {
    std::ostringstream os;
    os << name << ": " << describe(TetProblem::kFixedSizeMismatch) << " (" << mesh.fixed.size()
       << " flags, " << mesh.nodes.size() << " nodes)";
    throw std::invalid_argument(os.str());
  }
  if (mesh.tets.empty()) {
    throw std::invalid_argument(std::string(name) + ": " + describe(TetProblem::kNoTets));
  }
  for (std::size_t i = 0; i < mesh.tets.size(); ++i) {
    const TetProblem p = check_tet(mesh, i);
    if (p != TetProblem::kOk) {
      const Tet& t = mesh.tets[i];
      std::ostringstream os;
      os << name << ": tetrahedron " << i << " (nodes " << t[0] << ' ' << t[1] << ' ' << t[2] << ' '
         << t[3] << "): " << describe(p);
      throw std::invalid_argument(os.str());
    }
  }
}

TetQuality measure_quality(const TetMesh& mesh) {
  TetQuality q;
  if (mesh.tets.empty()) return q;
  q.min_volume_m3 = std::numeric_limits<double>::infinity();
  q.min_radius_ratio = std::numeric_limits<double>::infinity();
  q.min_dihedral_deg = 180.0;
  q.max_dihedral_deg = 0.0;
  q.min_edge_m = std::numeric_limits<double>::infinity();
  double edge_sum = 0.0;
  double ratio_sum = 0.0;
  // Faces opposite each vertex, counter-clockwise from outside for a positive tet.
  static constexpr std::array<std::array<int, 3>, 4> kFaces{
      {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};
  for (std::size_t i = 0; i < mesh.tets.size(); ++i) {
    std::array<Eigen::Vector3d, 4> p;
    for (std::size_t k = 0; k < 4; ++k)
      p[k] = mesh.nodes[static_cast<std::size_t>(mesh.tets[i][k])];
    const double v = signed_volume(p[0], p[1], p[2], p[3]);
    q.min_volume_m3 = std::min(q.min_volume_m3, v);
    q.total_volume_m3 += v;
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        const double l = (p[static_cast<std::size_t>(a)] - p[static_cast<std::size_t>(b)]).norm();
        q.min_edge_m = std::min(q.min_edge_m, l);
        q.max_edge_m = std::max(q.max_edge_m, l);
        edge_sum += l;
      }
    }
    std::array<Eigen::Vector3d, 4> n;  // outward face normals scaled by twice the face area
    double area_sum = 0.0;
    for (std::size_t f = 0; f < 4; ++f) {
      const auto& fc = kFaces[f];
      n[f] = (p[static_cast<std::size_t>(fc[1])] - p[static_cast<std::size_t>(fc[0])])
                 .cross(p[static_cast<std::size_t>(fc[2])] - p[static_cast<std::size_t>(fc[0])]);
      area_sum += 0.5 * n[f].norm();
    }
    const double r_in = 3.0 * std::abs(v) / area_sum;
    const Eigen::Vector3d a = p[1] - p[0];
    const Eigen::Vector3d b = p[2] - p[0];
    const Eigen::Vector3d c = p[3] - p[0];
    const double r_circ =
        (a.squaredNorm() * b.cross(c) + b.squaredNorm() * c.cross(a) + c.squaredNorm() * a.cross(b))
            .norm() /
        (12.0 * std::abs(v));
    const double ratio = 3.0 * r_in / r_circ;
    q.min_radius_ratio = std::min(q.min_radius_ratio, ratio);
    ratio_sum += ratio;
    for (std::size_t f = 0; f < 4; ++f) {
      for (std::size_t g = f + 1; g < 4; ++g) {
        const double cos_ng = n[f].dot(n[g]) / (n[f].norm() * n[g].norm());
        const double dihedral =
            180.0 - std::acos(std::clamp(cos_ng, -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
        q.min_dihedral_deg = std::min(q.min_dihedral_deg, dihedral);
        q.max_dihedral_deg = std::max(q.max_dihedral_deg, dihedral);
      }
    }
  }
  const auto count = static_cast<double>(mesh.tets.size());
  q.mean_edge_m = edge_sum / (6.0 * count);
  q.mean_radius_ratio = ratio_sum / count;
  return q;
}

std::size_t mark_fixed_on_plane(TetMesh& mesh, const Eigen::Vector3d& normal, double offset_m,
                                double tolerance_m) {
  const double len = normal.norm();
  if (!(len > 0.0) || !std::isfinite(offset_m) || !(tolerance_m >= 0.0)) {
    throw std::invalid_argument(
        "mark_fixed_on_plane: the plane normal must be non-zero and the "
        "offset and tolerance finite, tolerance >= 0");
  }
  mesh.fixed.resize(mesh.nodes.size(), 0);
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
    if (std::abs(normal.dot(mesh.nodes[i]) / len - offset_m / len) <= tolerance_m) {
      mesh.fixed[i] = 1;
    }
  }
  return mesh.fixed_count();
}

}  // namespace imp::host
