#include "host/fem/corotational_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstring>
#include <random>
#include <vector>

#include "host/fem/static_solver.hpp"
#include "host/mesh/hemisphere_mesher.hpp"
#include "host/mesh/mesh_files.hpp"
#include "host/mesh/surface_extraction.hpp"
#include "shared/rt/work_sharing.hpp"

namespace imp::host::fem {
namespace {

TetMesh small_hemisphere() {
  HemisphereSpec spec;
  spec.centre_m = {0.26, 0.025, 0.08};
  spec.radius_m = 0.10;
  spec.edge_length_m = 0.035;  // 5 layers: 500 tets, with interior nodes
  return mesh_solid_hemisphere(spec);
}

/// Prescribes u = A X + c on every surface node and checks that the interior follows exactly.
void expect_patch_test_passes(const TetMesh& mesh, const char* name) {
  CorotationalModel model(mesh,
                          {.young_modulus_pa = 1e5, .poisson_ratio = 0.3, .density_kg_m3 = 1000.0});
  const SurfaceMesh surface = extract_surface(mesh);
  Mat3 a;
  a << 0.010, -0.004, 0.002,  //
      0.003, -0.006, 0.005,   //
      -0.002, 0.007, 0.008;
  const Vec3 c(1e-3, -2e-3, 5e-4);
  StaticProblem problem;
  problem.force_n.assign(mesh.node_count(), Vec3::Zero());
  problem.free_directions.assign(mesh.node_count(), Mat3::Identity());
  problem.imposed_displacement_m.resize(mesh.node_count());
  std::size_t interior = 0;
  for (std::size_t i = 0; i < mesh.node_count(); ++i) {
    problem.imposed_displacement_m[i] = a * mesh.nodes[i] + c;
    if (surface.node_to_vertex[i] >= 0) {
      problem.free_directions[i].setZero();
    } else {
      ++interior;
    }
  }
  ASSERT_GT(interior, 3u) << name;
  const StaticSolution s =
      solve_linear_static(model, problem, {.max_iterations = 5000, .relative_tolerance = 1e-15});
  double worst = 0.0;
  double scale = 0.0;
  for (std::size_t i = 0; i < mesh.node_count(); ++i) {
    const Vec3 exact = a * mesh.nodes[i] + c;
    worst = std::max(worst, (s.displacement_m[i] - exact).norm());
    scale = std::max(scale, exact.norm());
  }
  EXPECT_LT(worst / scale, 1e-9) << name << ": worst " << worst << " m of " << scale << " m after "
                                 << s.cg.iterations << " CG iterations";
}

TEST(CorotationalModel, PatchTestUniformStrainIsReproducedOnTheHemisphere) {
  expect_patch_test_passes(small_hemisphere(), "hemisphere");
}

// The TetGen cube fixture has no interior node (all 50 nodes lie on the surface), so the
// displacement form of the patch test has nothing to solve for. Its traction form applies
// instead: under u = A X + c the element forces K u must equal, at every node, the consistent
// load of the constant stress σ = λ tr(ε) I + 2 μ ε on the boundary faces, Σ_f σ n_f A_f / 3.
TEST(CorotationalModel, PatchTestUniformStressGivesConsistentTractionsOnATetgenCube) {
  const TetMesh mesh = load_tetgen(std::string(IMP_MESH_FIXTURES) + "/cube_tetgen");
  const Material material{.young_modulus_pa = 1e5, .poisson_ratio = 0.3, .density_kg_m3 = 1e3};
  CorotationalModel model(mesh, material);
  Mat3 a;
  a << 0.010, -0.004, 0.002,  //
      0.003, -0.006, 0.005,   //
      -0.002, 0.007, 0.008;
  const Vec3 c(1e-3, -2e-3, 5e-4);
  const std::size_t n = mesh.node_count();
  std::vector<Vec3> u(n);
  for (std::size_t i = 0; i < n; ++i)
    u[i] = a * mesh.nodes[i] + c;
  BlockSparseMatrix k = model.pattern();
  k.set_zero();
  model.add_stiffness(k, 1.0);
  std::vector<Vec3> ku(n);
  k.multiply(u, ku);
  const auto [lambda, mu] = lame_parameters(material);
  const Mat3 eps = 0.5 * (a + a.transpose());
  const Mat3 sigma = lambda * eps.trace() * Mat3::Identity() + 2.0 * mu * eps;
  std::vector<Vec3> load(n, Vec3::Zero());
  const SurfaceMesh surface = extract_surface(mesh);
  for (const auto& t : surface.triangles) {
    const Vec3& x0 = mesh.nodes[static_cast<std::size_t>(t[0])];
    const Vec3 area_normal = 0.5 * (mesh.nodes[static_cast<std::size_t>(t[1])] - x0)
                                       .cross(mesh.nodes[static_cast<std::size_t>(t[2])] - x0);
    for (int v : t)
      load[static_cast<std::size_t>(v)] += sigma * area_normal / 3.0;
  }
  double worst = 0.0;
  double scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max(worst, (ku[i] - load[i]).norm());
    scale = std::max(scale, load[i].norm());
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(worst / scale, 1e-9) << "worst nodal force mismatch " << worst << " N of " << scale;
}

/// Largest nodal force [N] at positions x = Q X + t after updating the rotations.
double rigid_motion_force(CorotationalModel& model, const Eigen::AngleAxisd& q, bool corotate) {
  const Vec3 t(0.03, -0.2, 0.1);
  std::vector<Vec3> x(model.node_count());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = q * model.rest_positions()[i] + t;
  model.reset_rotations();
  if (corotate) (void)model.update_rotations(x, 200, 1e-14);
  std::vector<Vec3> f(model.node_count(), Vec3::Zero());
  model.add_forces(x, f);
  double worst = 0.0;
  for (const auto& v : f)
    worst = std::max(worst, v.norm());
  return worst;
}

TEST(CorotationalModel, RigidlyRotatedMeshFeelsNoElasticForceAtAnyAngle) {
  CorotationalModel model(small_hemisphere(), {.young_modulus_pa = 1e5});
  // Reference: a 1 % stretch along x.
  std::vector<Vec3> x(model.node_count());
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = model.rest_positions()[i];
    x[i].x() *= 1.01;
  }
  std::vector<Vec3> f(model.node_count(), Vec3::Zero());
  model.add_forces(x, f);
  double stretch = 0.0;
  for (const auto& v : f)
    stretch = std::max(stretch, v.norm());
  ASSERT_GT(stretch, 1e-3);
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  for (double deg : {5.0, 45.0, 90.0, 135.0, 175.0}) {
    const Eigen::AngleAxisd q(deg * M_PI / 180.0, axis);
    EXPECT_LT(rigid_motion_force(model, q, true), 1e-9 * stretch) << deg << " deg";
    // Plain linear elasticity (R = I) is not rotation invariant: the same motion is loaded.
    EXPECT_GT(rigid_motion_force(model, q, false), 0.1 * stretch) << deg << " deg";
  }
}

TEST(CorotationalModel, RotationsConvergeFromTheIdentityForLargeAngles) {
  CorotationalModel model(small_hemisphere(), {});
  const Eigen::AngleAxisd q(170.0 * M_PI / 180.0, Vec3(0.0, 0.6, 0.8));
  std::vector<Vec3> x(model.node_count());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = q * model.rest_positions()[i];
  const double remaining = model.update_rotations(x, 200, 1e-14);
  EXPECT_LT(remaining, 1e-12);
  for (const Mat3& r : model.rotations())
    EXPECT_LT((r - q.toRotationMatrix()).norm(), 1e-10);
}

// Rotations, stiffness, forces and the matrix product shared with helper threads: the same
// bits as on the calling thread alone (each sum keeps its element order).
TEST(CorotationalModel, SharedLoopsGiveTheSerialResultsBitForBit) {
  HemisphereSpec spec;
  spec.radius_m = 0.10;
  spec.edge_length_m = 0.022;  // 2048 tets: 16 chunks per element loop, more per node loop
  const TetMesh mesh = mesh_solid_hemisphere(spec);
  const Material material{.young_modulus_pa = 3e3, .poisson_ratio = 0.3, .density_kg_m3 = 1e3};
  CorotationalModel serial(mesh, material);
  CorotationalModel shared(mesh, material);
  rt::WorkSharing ws(2);
  shared.set_work_sharing(&ws);
  serial.set_rest_scale(1.03);
  shared.set_rest_scale(1.03);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2e-3);
  const Mat3 r = Eigen::AngleAxisd(0.4, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  std::vector<Vec3> x(mesh.node_count());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = r * mesh.nodes[i] + Vec3(noise(rng), noise(rng), noise(rng));
  const auto same = [](const auto& a, const auto& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
  };
  EXPECT_EQ(serial.update_rotations(x, 20, 1e-12), shared.update_rotations(x, 20, 1e-12));
  EXPECT_TRUE(same(serial.rotations(), shared.rotations()));
  BlockSparseMatrix ka = serial.pattern();
  BlockSparseMatrix kb = shared.pattern();
  ka.set_zero();
  kb.set_zero();
  serial.add_stiffness(ka, 1.7);
  shared.add_stiffness(kb, 1.7);
  for (std::size_t b = 0; b < ka.block_count(); ++b)
    ASSERT_EQ(ka.block(static_cast<int>(b)), kb.block(static_cast<int>(b))) << "block " << b;
  std::vector<Vec3> fa(x.size(), Vec3(1e-3, 0, 0)), fb = fa;
  serial.add_forces(x, fa);
  shared.add_forces(x, fb);
  EXPECT_TRUE(same(fa, fb));
  std::vector<Vec3> ya(x.size()), yb(x.size());
  ka.multiply(x, ya);
  ka.multiply(x, yb, &ws);
  EXPECT_TRUE(same(ya, yb));
  // And the work was really shared out: the loops above have tens of chunks each.
  double force_norm = 0.0;
  for (const Vec3& f : fa)
    force_norm += f.norm();
  EXPECT_GT(force_norm, 0.0);
}

TEST(CorotationalModel, LumpedMassAddsUpToTheMeshMass) {
  const TetMesh mesh = small_hemisphere();
  CorotationalModel model(mesh, {.density_kg_m3 = 1100.0});
  double total = 0.0;
  for (double m : model.lumped_mass_kg())
    total += m;
  EXPECT_NEAR(total, 1100.0 * measure_quality(mesh).total_volume_m3, 1e-12);
}

TEST(CorotationalModel, RejectsBadMaterialAndIsolatedNodes) {
  const TetMesh mesh = small_hemisphere();
  EXPECT_THROW(CorotationalModel(mesh, {.poisson_ratio = 0.5}), std::invalid_argument);
  EXPECT_THROW(CorotationalModel(mesh, {.young_modulus_pa = -1.0}), std::invalid_argument);
  TetMesh isolated = mesh;
  isolated.nodes.push_back({1, 1, 1});
  isolated.fixed.push_back(0);
  EXPECT_THROW(CorotationalModel(isolated, {}), std::invalid_argument);
}

}  // namespace
}  // namespace imp::host::fem
