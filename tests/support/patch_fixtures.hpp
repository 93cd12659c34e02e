// Test meshes for the canonical-space geometry: a jittered planar grid lifted onto a curved
// surface (random but non-degenerate), and a sphere cap whose canonical coordinates are the exact
// sphere log map. Each fixture owns its topology, index, state and DCS grid (heap-allocated: they
// are large) and hands out a PatchView.
#pragma once

#include <cstdint>
#include <memory>

#include "shared/geometry/patch_index.hpp"
#include "shared/geometry/surface_map.hpp"

namespace imp::test {

struct PatchFixture {
  geo::PatchTopology topology;
  geo::PatchIndex index;
  geo::PatchState state;
  geo::TriangleGrid dcs_grid;

  [[nodiscard]] geo::PatchView view() const { return {&topology, &index, &state, &dcs_grid}; }
  /// Rebuilds index and DCS grid after the arrays changed; aborts the test on failure.
  void finalize();
};

/// nx × ny grid over [0, size]² in SCS (centred on the origin), vertices jittered by `jitter`
/// (fraction of the spacing), each cell split along a random diagonal. DCS = a smooth
/// orientation-preserving distortion of SCS (a "breathing" surface); physical = the SCS point
/// lifted onto a smooth height field, normals from the height field's gradient.
[[nodiscard]] std::unique_ptr<PatchFixture> make_grid_patch(int nx, int ny, double size_m,
                                                            double jitter, std::uint32_t seed);

/// A sphere cap of radius `sphere_radius_m` centred at `center`, parameterised up to geodesic
/// radius `cap_radius_m` by rings of spacing ~`edge_m`: SCS = DCS = the exact log map at the
/// pole (x-axis = base x), physical = the exact exponential map, normals exact.
/// Reports the longest edge in canonical space through `max_edge_m`.
[[nodiscard]] std::unique_ptr<PatchFixture> make_sphere_cap_patch(double sphere_radius_m,
                                                                  double cap_radius_m,
                                                                  double edge_m,
                                                                  const geo::Vec3& center,
                                                                  double* max_edge_m = nullptr);

}  // namespace imp::test
