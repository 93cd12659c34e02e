// A clean triangulation of a spherical cap: concentric rings of vertices at equal geodesic
// spacing around the pole, each ring with as many vertices as keeps the edges near the asked
// length. Every vertex lies exactly on the sphere. Used as the reference surface of the DEM
// accuracy tests and benchmarks and as a stand-in surface for the patch stage.
#pragma once

#include <Eigen/Core>

#include "host/surface/triangle_mesh.hpp"

namespace imp::host {

struct SphereCapSpec {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  ///< sphere centre [m]
  double sphere_radius_m = 0.10;                       ///< sphere radius R [m]
  double cap_radius_m = 0.03;  ///< geodesic radius of the cap, measured from the pole [m]
  double edge_m = 0.002;       ///< target edge length [m]
};

/// The cap around the pole centre + R·(0, 0, 1). Vertex 0 is the pole; ring k (k = 1..K) sits at
/// geodesic distance k·cap_radius/K with K = ceil(cap_radius / edge). Triangles are
/// counter-clockwise seen from outside the sphere.
/// @throws std::invalid_argument unless 0 < edge ≤ cap_radius < π·R.
[[nodiscard]] TriangleMesh make_sphere_cap(const SphereCapSpec& spec);

}  // namespace imp::host
