#include "host/patch/patch_config.hpp"

#include <cmath>

namespace imp::host {

void bind(config::Section& s, PatchConfig& c) {
  s.integer_as("seed_vertex", c.seed_vertex, {-1, 1'000'000'000},
               "index of the seed vertex in the tracked surface; -1: the vertex nearest to "
               "seed_point");
  s.numbers("seed_point", c.seed_point_m, {-10.0, 10.0}, "m",
            "point (robot base frame) whose nearest surface vertex becomes the seed");
  s.number("radius", c.radius_m, {1e-4, 1.0}, "m",
           "geodesic radius of the patch around the seed at selection time");
  s.numbers("reference_direction", c.reference_direction, {-1.0, 1.0}, "",
            "direction (robot base frame) projected onto the seed tangent plane to give the SCS "
            "u axis");
  s.number("umbilic_relative", c.umbilic_relative, {0.0, 10.0}, "",
           "Group B falls back to Group A where |k1 - k2| < umbilic_relative * max|k| + "
           "umbilic_absolute");
  s.number("umbilic_absolute", c.umbilic_absolute_1pm, {0.0, 1e4}, "1/m",
           "absolute part of the umbilic test");
  s.integer_as("normal_rings", c.normal_rings, {0, 4},
               "vertex normals: 0 = angle-weighted face normals; k = a quadric fitted over each "
               "vertex's k ring");
  if (s.reading()) {
    const double n = std::hypot(c.reference_direction[0], c.reference_direction[1],
                                c.reference_direction[2]);
    if (!(n > 1e-6)) s.fail("reference_direction", "must not be the zero vector");
  }
}

}  // namespace imp::host
