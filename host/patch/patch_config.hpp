// Configuration of the surface patch stage: where the patch is, how large, how its canonical
// spaces are oriented and when its Group B tangents fall back to Group A.
#pragma once

#include <array>
#include <cstdint>

#include "shared/config/config.hpp"

namespace imp::host {

struct PatchConfig {
  /// Seed material vertex of the DEM, as an index into the tracked surface; −1: use the surface
  /// vertex nearest to `seed_point_m`.
  std::int64_t seed_vertex = -1;
  /// Point whose nearest surface vertex becomes the seed when seed_vertex is −1 [m, robot base
  /// frame]. Default: the pole of the simulated balloon (centre (0.26, 0.025, 0.08), R = 0.10).
  std::array<double, 3> seed_point_m{0.26, 0.025, 0.18};
  /// Geodesic (DEM-estimated) radius around the seed, at selection time, that the patch covers
  /// [m]: every surface triangle with a vertex within it is in the patch, so the patch reaches
  /// up to an edge beyond. The evaluation's circle has a geodesic radius of 2.5 cm and grows
  /// with the object.
  double radius_m = 0.035;
  /// The SCS u axis at the seed is this direction projected onto the seed's tangent plane (robot
  /// base frame, any length). The DCS carries it from frame to frame.
  std::array<double, 3> reference_direction{1.0, 0.0, 0.0};
  /// Group B falls back to the Group A direction (SCS +u) on a triangle where the principal
  /// curvatures differ by less than umbilic_relative·max(|k1|, |k2|) + umbilic_absolute_1pm.
  double umbilic_relative = 0.25;
  double umbilic_absolute_1pm = 0.5;  ///< [1/m]
  /// Vertex normals of the patch (and so the target's shaded normal): 0 = the angle-weighted
  /// average of the incident faces; k ≥ 1 = a quadric fitted over each vertex's k ring
  /// (host/surface/fitted_normals.hpp), which averages the tracking noise over a longer baseline.
  int normal_rings = 2;
};

void bind(config::Section& s, PatchConfig& c);

}  // namespace imp::host
