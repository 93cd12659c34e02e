// Freudenthal (Kuhn) subdivision of the corner simplex {i, j, k ≥ 0, i + j + k ≤ n} of the
// integer lattice into n³ tetrahedra; shared by the hemisphere and shell-sector meshers.
#pragma once

#include <array>
#include <vector>

namespace imp::host::detail {

using LatticeTet = std::array<std::array<int, 3>, 4>;  ///< four lattice points (i, j, k)

/// The n³ tetrahedra, orientation unspecified. The triangulation it induces on each face
/// i = 0, j = 0, k = 0 depends only on the two remaining coordinates, so mirrored copies conform.
[[nodiscard]] std::vector<LatticeTet> freudenthal_corner_simplex(int n);

}  // namespace imp::host::detail
