#include "host/fem/pcg_solver.hpp"

#include <gtest/gtest.h>

#include <random>

#include "host/fem/corotational_model.hpp"
#include "host/mesh/hemisphere_mesher.hpp"

namespace imp::host::fem {
namespace {

struct System {
  TetMesh mesh;
  BlockSparseMatrix a;
};

/// K + c·M of a small hemisphere: symmetric positive definite.
System spd_system() {
  System s;
  HemisphereSpec spec;
  spec.edge_length_m = 0.045;
  s.mesh = mesh_solid_hemisphere(spec);
  CorotationalModel model(s.mesh, {.young_modulus_pa = 1e4});
  s.a = model.pattern();
  s.a.set_zero();
  model.add_stiffness(s.a, 1.0);
  model.add_mass(s.a, 1e3);
  return s;
}

std::vector<Vec3> random_vectors(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> v(n);
  for (auto& x : v) x = Vec3(u(rng), u(rng), u(rng));
  return v;
}

TEST(PcgSolver, SolvesAnSpdSystemToTheRequestedTolerance) {
  System s = spd_system();
  const std::size_t n = s.a.block_rows();
  const auto x_true = random_vectors(n, 7);
  std::vector<Vec3> b(n);
  s.a.multiply(x_true, b);
  std::vector<Vec3> x(n, Vec3::Zero());
  PcgSolver cg(n);
  const CgResult r = cg.solve(s.a, b, x, {}, {.max_iterations = 1000, .relative_tolerance = 1e-12});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.relative_residual, 1e-12);
  double err = 0.0;
  for (std::size_t i = 0; i < n; ++i) err = std::max(err, (x[i] - x_true[i]).norm());
  EXPECT_LT(err, 1e-8);
}

TEST(PcgSolver, WarmStartFromTheSolutionNeedsNoIteration) {
  System s = spd_system();
  const std::size_t n = s.a.block_rows();
  const auto x_true = random_vectors(n, 3);
  std::vector<Vec3> b(n);
  s.a.multiply(x_true, b);
  std::vector<Vec3> x = x_true;
  PcgSolver cg(n);
  const CgResult r = cg.solve(s.a, b, x, {}, {.max_iterations = 100, .relative_tolerance = 1e-9});
  EXPECT_EQ(r.iterations, 0);
}

TEST(PcgSolver, FilteredDirectionsStayZeroAndTheRestSolvesTheReducedSystem) {
  System s = spd_system();
  const std::size_t n = s.a.block_rows();
  std::vector<Mat3> filter(n, Mat3::Identity());
  const Vec3 normal = Vec3(0.0, 0.6, 0.8);
  for (std::size_t i = 0; i < n; i += 3) filter[i].setZero();
  for (std::size_t i = 1; i < n; i += 3) filter[i] = Mat3::Identity() - normal * normal.transpose();
  const auto b = random_vectors(n, 11);
  std::vector<Vec3> x(n, Vec3::Ones());
  PcgSolver cg(n);
  const CgResult r =
      cg.solve(s.a, b, x, filter, {.max_iterations = 2000, .relative_tolerance = 1e-12});
  EXPECT_TRUE(r.converged);
  std::vector<Vec3> ax(n);
  s.a.multiply(x, ax);
  double worst_residual = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 3 == 0) {
      EXPECT_EQ(x[i].norm(), 0.0);
    }
    if (i % 3 == 1) {
      EXPECT_NEAR(x[i].dot(normal), 0.0, 1e-14);
    }
    worst_residual = std::max(worst_residual, (filter[i] * (b[i] - ax[i])).norm());
  }
  EXPECT_LT(worst_residual, 1e-9);
}

}  // namespace
}  // namespace imp::host::fem
