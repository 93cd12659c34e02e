// The tetrahedral mesh of a tracked object: nodes, linear tetrahedra and fixed-node flags.
//
// Conventions (every producer in host/mesh/ guarantees them, validate() checks them):
//   - nodes in metres, in the mesh's own frame (the tracker places the mesh in the robot base
//     frame by a rigid transform);
//   - every tetrahedron (a, b, c, d) is positively oriented: det(b − a, c − a, d − a) > 0, so the
//     faces (b, c, d), (a, d, c), (a, b, d), (a, c, b) are counter-clockwise seen from outside;
//   - `fixed[i] != 0` marks node i as held in place (Dirichlet node, e.g. the object's base).
// Host code: functions may allocate and throw.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace imp::host {

using Tet = std::array<int, 4>;

struct TetMesh {
  std::vector<Eigen::Vector3d> nodes;  ///< [m], mesh frame
  std::vector<Tet> tets;               ///< node indices, positively oriented
  std::vector<std::uint8_t> fixed;     ///< one flag per node, 1 = fixed

  [[nodiscard]] std::size_t node_count() const { return nodes.size(); }
  [[nodiscard]] std::size_t tet_count() const { return tets.size(); }
  [[nodiscard]] std::size_t fixed_count() const;
};

/// A malformed or unreadable mesh file. what() reads "<file>:<line>: <problem>" (line 0 when the
/// problem is not tied to one line, e.g. a file that cannot be opened).
class MeshFileError : public std::runtime_error {
 public:
  MeshFileError(std::string file, int line, const std::string& message);
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

/// Signed volume of the tetrahedron (a, b, c, d) [m³]: det(b − a, c − a, d − a) / 6.
[[nodiscard]] double signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c, const Eigen::Vector3d& d);
[[nodiscard]] double signed_volume(const TetMesh& mesh, std::size_t tet);

/// Volume below which a tet counts as degenerate: `kDegenerateRatio` times the cube of its
/// longest edge divided by 6√2 (the volume of the regular tet with that edge).
inline constexpr double kDegenerateRatio = 1e-6;

/// Why a mesh is not usable; kOk when it is.
enum class TetProblem : std::uint8_t {
  kOk = 0,
  kNoTets,
  kIndexOutOfRange,
  kRepeatedIndex,
  kNonFiniteNode,
  kInverted,
  kDegenerate,
  kFixedSizeMismatch,
};

/// Checks the conventions above for tet `i`. Nodes must be finite.
[[nodiscard]] TetProblem check_tet(const TetMesh& mesh, std::size_t i);

/// Throws std::invalid_argument naming `name`, the first bad tet and what is wrong with it.
void validate(const TetMesh& mesh, std::string_view name);

/// Shape quality of a mesh. The radius ratio is 3·r_in / r_circ (1 for the regular tet, → 0
/// for slivers and needles); dihedral angles in degrees.
struct TetQuality {
  double min_volume_m3 = 0.0;
  double total_volume_m3 = 0.0;
  double min_radius_ratio = 0.0;
  double mean_radius_ratio = 0.0;
  double min_dihedral_deg = 0.0;
  double max_dihedral_deg = 0.0;
  double min_edge_m = 0.0;
  double mean_edge_m = 0.0;
  double max_edge_m = 0.0;
};
[[nodiscard]] TetQuality measure_quality(const TetMesh& mesh);

/// Marks as fixed every node within `tolerance_m` of the plane {x : normal·x = offset_m}
/// (`normal` need not be unit). Returns how many nodes are fixed afterwards.
std::size_t mark_fixed_on_plane(TetMesh& mesh, const Eigen::Vector3d& normal, double offset_m,
                                double tolerance_m);

}  // namespace imp::host
