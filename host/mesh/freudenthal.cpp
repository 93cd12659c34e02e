#include "host/mesh/freudenthal.hpp"

#include <algorithm>

namespace imp::host::detail {

std::vector<LatticeTet> freudenthal_corner_simplex(int n) {
  // In the unimodular coordinates y = (i + j + k, j + k, k) the simplex is the Kuhn simplex
  // {n ≥ y1 ≥ y2 ≥ y3 ≥ 0}, a union of the Kuhn tetrahedra of the unit cubes of the lattice.
  std::vector<LatticeTet> out;
  out.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) *
              static_cast<std::size_t>(n));
  const auto inside = [n](const std::array<int, 3>& y) {
    return n >= y[0] && y[0] >= y[1] && y[1] >= y[2] && y[2] >= 0;
  };
  std::array<int, 3> perm{0, 1, 2};
  std::vector<std::array<int, 3>> perms;
  do {
    perms.push_back(perm);
  } while (std::next_permutation(perm.begin(), perm.end()));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b <= a; ++b) {
      for (int c = 0; c <= b; ++c) {
        for (const auto& s : perms) {
          std::array<std::array<int, 3>, 4> y;
          y[0] = {a, b, c};
          for (int v = 1; v < 4; ++v) {
            y[static_cast<std::size_t>(v)] = y[static_cast<std::size_t>(v - 1)];
            ++y[static_cast<std::size_t>(v)]
               [static_cast<std::size_t>(s[static_cast<std::size_t>(v - 1)])];
          }
          if (!std::all_of(y.begin(), y.end(), inside)) continue;
          LatticeTet t;
          for (std::size_t v = 0; v < 4; ++v) {
            t[v] = {y[v][0] - y[v][1], y[v][1] - y[v][2], y[v][2]};
          }
          out.push_back(t);
        }
      }
    }
  }
  return out;
}

}  // namespace imp::host::detail
