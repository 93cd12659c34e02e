// A plain indexed triangle mesh, the currency between the host's mesh stages (FEM surface,
// patch selection, DEM, the parameterisation tool).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

namespace imp::host {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;      ///< [m]
  std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise seen from outside
};

}  // namespace imp::host
