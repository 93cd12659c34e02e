// Where the tracked object's tetrahedral mesh comes from: the built-in solid hemisphere or a
// TetGen/Gmsh file, and where it stands in the robot base frame (TOML table [object]).
#pragma once

#include <array>
#include <string>

#include <Eigen/Geometry>

#include "host/mesh/tet_mesh.hpp"
#include "shared/config/config.hpp"

namespace imp::host {

struct ObjectMeshConfig {
  /// Tetrahedral mesh file (.msh, .node or .ele); empty = the built-in solid hemisphere.
  std::string file;
  /// TetGen boundary marker / Gmsh physical tag whose nodes are fixed (−1: none; the nodes on
  /// the plane z = 0 of the mesh frame are then fixed).
  long long fixed_marker = -1;
  double radius_m = 0.10;        ///< built-in hemisphere radius [m]
  double edge_length_m = 0.022;  ///< built-in hemisphere mean edge [m] (2048 tets at R = 0.1)
  /// Pose of the mesh frame in the robot base frame: position [m] and roll/pitch/yaw [deg]
  /// (R = Rz(yaw)·Ry(pitch)·Rx(roll)). Default: the simulated balloon's base centre.
  std::array<double, 3> position_m{0.26, 0.025, 0.08};
  std::array<double, 3> rpy_deg{0.0, 0.0, 0.0};
};

void bind(config::Section& s, ObjectMeshConfig& c);

/// The mesh in its own frame (built or loaded). Throws MeshFileError / std::invalid_argument.
[[nodiscard]] TetMesh build_object_mesh(const ObjectMeshConfig& c);
/// T_base_mesh from position_m and rpy_deg.
[[nodiscard]] Eigen::Isometry3d object_pose(const ObjectMeshConfig& c);

}  // namespace imp::host
