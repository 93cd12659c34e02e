#include "host/surface/sphere_cap.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace imp::host {

TriangleMesh make_sphere_cap(const SphereCapSpec& spec) {
  const double r = spec.sphere_radius_m;
  if (!(r > 0.0) || !std::isfinite(r)) {
    throw std::invalid_argument("sphere cap: sphere radius " + std::to_string(r) +
                                " m must be positive");
  }
  if (!(spec.edge_m > 0.0) || !(spec.edge_m <= spec.cap_radius_m) ||
      !(spec.cap_radius_m < std::numbers::pi * r)) {
    throw std::invalid_argument("sphere cap: need 0 < edge (" + std::to_string(spec.edge_m) +
                                " m) <= cap radius (" + std::to_string(spec.cap_radius_m) +
                                " m) < pi * sphere radius");
  }
  const int rings = static_cast<int>(std::ceil(spec.cap_radius_m / spec.edge_m - 1e-9));
  const double step = spec.cap_radius_m / rings;
  TriangleMesh mesh;
  std::vector<int> first(static_cast<std::size_t>(rings) + 2, 0);  // first vertex of each ring
  std::vector<int> count(static_cast<std::size_t>(rings) + 1, 1);
  mesh.vertices.push_back(spec.centre_m + Eigen::Vector3d(0.0, 0.0, r));
  std::vector<double> phase(static_cast<std::size_t>(rings) + 1, 0.0);
  for (int k = 1; k <= rings; ++k) {
    const double theta = k * step / r;
    const int n = std::max(
        6, static_cast<int>(std::lround(2.0 * std::numbers::pi * r * std::sin(theta) / step)));
    first[static_cast<std::size_t>(k)] = static_cast<int>(mesh.vertices.size());
    count[static_cast<std::size_t>(k)] = n;
    phase[static_cast<std::size_t>(k)] = (k % 2) * 0.5;
    for (int i = 0; i < n; ++i) {
      const double alpha = 2.0 * std::numbers::pi * (i + phase[static_cast<std::size_t>(k)]) / n;
      mesh.vertices.push_back(spec.centre_m + r * Eigen::Vector3d(std::sin(theta) * std::cos(alpha),
                                                                  std::sin(theta) * std::sin(alpha),
                                                                  std::cos(theta)));
    }
  }
  // Ring 1 is a fan around the pole; between rings k-1 and k the two circles are zipped by
  // angle, always advancing on the ring whose next vertex comes first. With angles increasing
  // counter-clockwise seen from +z, (inner, outer, outer-next) and (inner, outer, inner-next) are
  // counter-clockwise seen from outside.
  for (int i = 0; i < count[1]; ++i) {
    mesh.triangles.push_back({0, first[1] + i, first[1] + (i + 1) % count[1]});
  }
  for (int k = 2; k <= rings; ++k) {
    const int na = count[static_cast<std::size_t>(k - 1)];
    const int nb = count[static_cast<std::size_t>(k)];
    const double pa = phase[static_cast<std::size_t>(k - 1)];
    const double pb = phase[static_cast<std::size_t>(k)];
    const int fa = first[static_cast<std::size_t>(k - 1)];
    const int fb = first[static_cast<std::size_t>(k)];
    int i = 0;
    int j = 0;
    while (i < na || j < nb) {
      const double next_a = (i + 1 + pa) / na;
      const double next_b = (j + 1 + pb) / nb;
      if (j == nb || (i < na && next_a < next_b)) {
        mesh.triangles.push_back({fa + i % na, fb + j % nb, fa + (i + 1) % na});
        ++i;
      } else {
        mesh.triangles.push_back({fa + i % na, fb + j % nb, fb + (j + 1) % nb});
        ++j;
      }
    }
  }
  return mesh;
}

}  // namespace imp::host
