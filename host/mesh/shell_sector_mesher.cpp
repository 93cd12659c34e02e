#include "host/mesh/shell_sector_mesher.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imp::host {

TetMesh mesh_spherical_shell_octant(const ShellOctantSpec& spec) {
  const double a = spec.inner_radius_m;
  const double b = spec.outer_radius_m;
  const int m = spec.surface_divisions;
  const int layers = spec.radial_layers;
  if (!(a > 0.0) || !(b > a) || !std::isfinite(b) || m < 1 || m > 256 || layers < 1 ||
      layers > 256) {
    throw std::invalid_argument(
        "shell octant mesher: need 0 < inner radius < outer radius (got " + std::to_string(a) +
        ", " + std::to_string(b) + " m), 1 <= surface_divisions <= 256 (got " + std::to_string(m) +
        ") and 1 <= radial_layers <= 256 (got " + std::to_string(layers) + ")");
  }
  // Surface lattice points (i, j), k = m − i − j, numbered row by row.
  std::vector<Eigen::Vector3d> dirs;
  std::vector<int> index((static_cast<std::size_t>(m) + 1) * (static_cast<std::size_t>(m) + 1), -1);
  const auto at = [&](int i, int j) -> int& {
    return index[static_cast<std::size_t>(i) * (static_cast<std::size_t>(m) + 1) +
                 static_cast<std::size_t>(j)];
  };
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; i + j <= m; ++j) {
      at(i, j) = static_cast<int>(dirs.size());
      dirs.push_back(Eigen::Vector3d(i, j, m - i - j).normalized());
    }
  }
  std::vector<std::array<int, 3>> tris;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; i + j < m; ++j) {
      tris.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
      if (i + j + 2 <= m) tris.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  const auto ns = static_cast<int>(dirs.size());
  TetMesh mesh;
  for (int l = 0; l <= layers; ++l) {
    const double r = a + (b - a) * static_cast<double>(l) / layers;
    for (const auto& d : dirs)
      mesh.nodes.push_back(r * d);
  }
  mesh.fixed.assign(mesh.nodes.size(), 0);
  for (int l = 0; l < layers; ++l) {
    for (auto t : tris) {
      std::sort(t.begin(), t.end());
      const int v0 = l * ns + t[0];
      const int v1 = l * ns + t[1];
      const int v2 = l * ns + t[2];
      const int w0 = v0 + ns;
      const int w1 = v1 + ns;
      const int w2 = v2 + ns;
      for (Tet tet : {Tet{v0, v1, v2, w2}, Tet{v0, v1, w1, w2}, Tet{v0, w0, w1, w2}}) {
        if (signed_volume(mesh.nodes[static_cast<std::size_t>(tet[0])],
                          mesh.nodes[static_cast<std::size_t>(tet[1])],
                          mesh.nodes[static_cast<std::size_t>(tet[2])],
                          mesh.nodes[static_cast<std::size_t>(tet[3])]) < 0.0) {
          std::swap(tet[2], tet[3]);
        }
        mesh.tets.push_back(tet);
      }
    }
  }
  return mesh;
}

}  // namespace imp::host
