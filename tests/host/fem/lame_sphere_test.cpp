// Thick hollow sphere under internal pressure (Lamé): the octant of the shell with symmetry
// conditions, against u(r) = p a³ / (E (b³ − a³)) · [(1 − 2ν) r + (1 + ν) b³ / (2 r²)].
// The mesh is documented in docs/meshes.md.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "host/fem/static_solver.hpp"
#include "host/mesh/shell_sector_mesher.hpp"
#include "host/mesh/surface_extraction.hpp"

namespace imp::host::fem {
namespace {

constexpr double kA = 0.05;   // inner radius [m]
constexpr double kB = 0.10;   // outer radius [m]
constexpr double kE = 1.0e4;  // [Pa]
constexpr double kNu = 0.3;
constexpr double kP = 100.0;  // internal pressure [Pa]

double lame_radial_displacement(double r) {
  return kP * kA * kA * kA / (kE * (kB * kB * kB - kA * kA * kA)) *
         ((1.0 - 2.0 * kNu) * r + (1.0 + kNu) * kB * kB * kB / (2.0 * r * r));
}

struct LameResult {
  double worst_relative_error = 0.0;
  double inner_relative_error = 0.0;
  std::size_t tets = 0;
};

LameResult solve_octant(int surface_divisions, int radial_layers) {
  const TetMesh mesh = mesh_spherical_shell_octant({.inner_radius_m = kA,
                                                    .outer_radius_m = kB,
                                                    .surface_divisions = surface_divisions,
                                                    .radial_layers = radial_layers});
  CorotationalModel model(mesh, {.young_modulus_pa = kE, .poisson_ratio = kNu});
  const std::size_t n = mesh.node_count();
  StaticProblem problem;
  problem.force_n.assign(n, Vec3::Zero());
  problem.free_directions.assign(n, Mat3::Identity());
  for (std::size_t i = 0; i < n; ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      if (mesh.nodes[i][axis] == 0.0) {  // symmetry plane: no normal displacement
        problem.free_directions[i] -= Vec3::Unit(axis) * Vec3::Unit(axis).transpose();
      }
    }
  }
  // Pressure on the inner faces: each node of a face gets −p·A·n_out / 3.
  const SurfaceMesh surface = extract_surface(mesh);
  for (const auto& t : surface.triangles) {
    const Vec3& x0 = mesh.nodes[static_cast<std::size_t>(t[0])];
    const Vec3& x1 = mesh.nodes[static_cast<std::size_t>(t[1])];
    const Vec3& x2 = mesh.nodes[static_cast<std::size_t>(t[2])];
    const double tol = 1e-9;
    if (std::abs(x0.norm() - kA) > tol || std::abs(x1.norm() - kA) > tol ||
        std::abs(x2.norm() - kA) > tol) {
      continue;
    }
    const Vec3 area_normal = 0.5 * (x1 - x0).cross(x2 - x0);  // outward of the solid: inward
    for (int v : t)
      problem.force_n[static_cast<std::size_t>(v)] -= kP * area_normal / 3.0;
  }
  const StaticSolution s =
      solve_linear_static(model, problem, {.max_iterations = 20000, .relative_tolerance = 1e-12});
  EXPECT_TRUE(s.cg.converged) << s.cg.iterations << " iterations, residual "
                              << s.cg.relative_residual;
  LameResult out;
  out.tets = mesh.tet_count();
  for (std::size_t i = 0; i < n; ++i) {
    const double r = mesh.nodes[i].norm();
    const double u_r = s.displacement_m[i].dot(mesh.nodes[i] / r);
    const double exact = lame_radial_displacement(r);
    const double err = std::abs(u_r - exact) / exact;
    out.worst_relative_error = std::max(out.worst_relative_error, err);
    if (std::abs(r - kA) < 1e-9) out.inner_relative_error = std::max(out.inner_relative_error, err);
  }
  return out;
}

// Linear tetrahedra are too stiff on a coarse mesh, and the error sits on the inner surface where
// the strain gradient is steepest (measured worst radial error: 7.8 % at 12 divisions × 8 layers,
// 3456 tets; 3.4 % at 16 × 16; 2.6 % at 16 × 24; see docs/meshes.md). The documented mesh is
// 16 surface divisions × 24 radial layers, 18 432 tets.
TEST(LameSphere, RadialDisplacementMatchesLameWithinThreePercent) {
  const LameResult r = solve_octant(16, 24);
  RecordProperty("tets", static_cast<int>(r.tets));
  EXPECT_EQ(r.tets, 18432u);
  EXPECT_LT(r.worst_relative_error, 0.03) << "inner surface: " << r.inner_relative_error;
  std::printf("Lamé octant, %zu tets: worst radial error %.2f %%, on the inner surface %.2f %%\n",
              r.tets, 100.0 * r.worst_relative_error, 100.0 * r.inner_relative_error);
}

TEST(LameSphere, ErrorShrinksWhenTheMeshIsRefined) {
  const LameResult coarse = solve_octant(4, 6);
  const LameResult fine = solve_octant(8, 12);
  EXPECT_LT(fine.worst_relative_error, 0.6 * coarse.worst_relative_error);
}

}  // namespace
}  // namespace imp::host::fem
