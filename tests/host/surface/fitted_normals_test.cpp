// Vertex normals fitted over k rings: the rings themselves, exactness on a plane and a clean
// sphere, noise averaged better than the angle-weighted normals, fall-backs and bad set-ups.
#include "host/surface/fitted_normals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "host/surface/sphere_cap.hpp"
#include "host/surface/vertex_normals.hpp"

namespace imp::host {
namespace {

using Vec3 = Eigen::Vector3d;

/// An n×n grid of unit spacing in the plane z = 0, two triangles per cell, counter-clockwise
/// seen from +z. Vertex (i, j) has index i + n·j.
TriangleMesh grid(int n) {
  TriangleMesh m;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) m.vertices.emplace_back(i, j, 0.0);
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = i + n * j;
      m.triangles.push_back({a, a + 1, a + 1 + n});
      m.triangles.push_back({a, a + 1 + n, a + n});
    }
  }
  return m;
}

std::vector<Vec3> angle_weighted(const TriangleMesh& m) {
  std::vector<Vec3> n(m.vertices.size());
  compute_vertex_normals(m, n);
  return n;
}

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

std::vector<std::uint32_t> sorted(std::span<const std::uint32_t> s) {
  std::vector<std::uint32_t> v(s.begin(), s.end());
  std::sort(v.begin(), v.end());
  return v;
}

TEST(FittedNormals, NeighboursAreTheKRingsWithoutTheVertex) {
  const TriangleMesh m = grid(4);  // 16 vertices
  const FittedNormals one(m.vertices.size(), m.triangles, 1);
  const FittedNormals two(m.vertices.size(), m.triangles, 2);
  // Corner 0 touches 1, 4 and 5 (the diagonal of its cell).
  EXPECT_EQ(sorted(one.neighbours(0)), (std::vector<std::uint32_t>{1, 4, 5}));
  // Two steps from 0: also 2, 6, 8, 9, 10.
  EXPECT_EQ(sorted(two.neighbours(0)), (std::vector<std::uint32_t>{1, 2, 4, 5, 6, 8, 9, 10}));
  // An interior vertex (5) has six one-ring neighbours in this triangulation.
  EXPECT_EQ(one.neighbours(5).size(), 6U);
  EXPECT_EQ(one.rings(), 1);
  EXPECT_EQ(two.vertex_count(), 16U);
}

TEST(FittedNormals, AreExactOnAPlaneAndOnTheSideOfTheInitialNormals) {
  TriangleMesh m = grid(6);
  const FittedNormals fit(m.vertices.size(), m.triangles, 2);
  // Two corners touch a single triangle: their two rings hold fewer than 6 neighbours.
  std::size_t underdetermined = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    if (fit.neighbours(v).size() < 6) ++underdetermined;
  }
  EXPECT_EQ(underdetermined, 2U);
  std::vector<Vec3> up(m.vertices.size(), Vec3::UnitZ());
  std::vector<Vec3> out(m.vertices.size());
  EXPECT_EQ(fit.compute(m.vertices, up, out), underdetermined);
  for (const Vec3& n : out) EXPECT_LT(angle(n, Vec3::UnitZ()), 1e-12);
  // A tilted initial normal is corrected to the plane's where the fit is determined.
  const Vec3 tilt = Vec3(0.2, -0.1, 1.0).normalized();
  std::vector<Vec3> tilted(m.vertices.size(), tilt);
  EXPECT_EQ(fit.compute(m.vertices, tilted, out), underdetermined);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_LT(angle(out[v], fit.neighbours(v).size() < 6 ? tilt : Vec3::UnitZ()), 1e-9) << v;
  }
  // Seen from below, the normals point down.
  std::vector<Vec3> down(m.vertices.size(), -Vec3::UnitZ());
  (void)fit.compute(m.vertices, down, out);
  for (const Vec3& n : out) EXPECT_LT(angle(n, -Vec3::UnitZ()), 1e-12);
}

TEST(FittedNormals, FollowACleanSphereAtLeastAsWellAsTheAngleWeightedNormals) {
  const Vec3 c(0.26, 0.025, 0.08);
  const TriangleMesh m = make_sphere_cap({c, 0.10, 0.04, 0.008});
  const std::vector<Vec3> initial = angle_weighted(m);
  const FittedNormals fit(m.vertices.size(), m.triangles, 2);
  std::vector<Vec3> out(m.vertices.size());
  EXPECT_EQ(fit.compute(m.vertices, initial, out), 0U);
  double worst_fit = 0.0, worst_faces = 0.0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const Vec3 exact = (m.vertices[v] - c).normalized();
    worst_fit = std::max(worst_fit, angle(out[v], exact));
    worst_faces = std::max(worst_faces, angle(initial[v], exact));
  }
  std::printf("clean sphere, 8 mm edges: worst normal error fitted %.2e rad, faces %.2e rad\n",
              worst_fit, worst_faces);
  EXPECT_LT(worst_fit, 2e-3);
  EXPECT_LE(worst_fit, worst_faces);
}

TEST(FittedNormals, AverageOutPositionNoiseBetterThanTheAngleWeightedNormals) {
  // The dry run's set-up: R = 10 cm, 1.5 cm edges, vertex noise 0.2 mm (the tracker's RMS).
  const Vec3 c(0.26, 0.025, 0.08);
  const TriangleMesh clean = make_sphere_cap({c, 0.10, 0.06, 0.015});
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.0002);
  double sq_fit = 0.0, sq_faces = 0.0;
  std::size_t n = 0;
  for (int trial = 0; trial < 20; ++trial) {
    TriangleMesh m = clean;
    for (Vec3& p : m.vertices) p += Vec3(noise(rng), noise(rng), noise(rng));
    const std::vector<Vec3> initial = angle_weighted(m);
    const FittedNormals fit(m.vertices.size(), m.triangles, 2);
    std::vector<Vec3> out(m.vertices.size());
    (void)fit.compute(m.vertices, initial, out);
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Vec3 exact = (clean.vertices[v] - c).normalized();
      sq_fit += std::pow(angle(out[v], exact), 2);
      sq_faces += std::pow(angle(initial[v], exact), 2);
      ++n;
    }
  }
  const double rms_fit = std::sqrt(sq_fit / static_cast<double>(n));
  const double rms_faces = std::sqrt(sq_faces / static_cast<double>(n));
  std::printf("noise 0.2 mm, 1.5 cm edges: RMS normal error fitted (2 rings) %.2e rad, faces "
              "%.2e rad\n",
              rms_fit, rms_faces);
  EXPECT_LT(rms_fit, 0.5 * rms_faces);
}

TEST(FittedNormals, ASubsetGetsTheSameNormalsAndLeavesTheRestAlone) {
  const Vec3 c(0.0, 0.0, 0.0);
  TriangleMesh m = make_sphere_cap({c, 0.10, 0.05, 0.01});
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0002);
  for (Vec3& p : m.vertices) p += Vec3(noise(rng), noise(rng), noise(rng));
  const std::vector<Vec3> initial = angle_weighted(m);
  const FittedNormals fit(m.vertices.size(), m.triangles, 2);
  std::vector<Vec3> all(m.vertices.size());
  (void)fit.compute(m.vertices, initial, all);
  const std::vector<std::int32_t> subset{0, 3, 7, 11};
  std::vector<Vec3> some(m.vertices.size(), Vec3(9, 9, 9));
  EXPECT_EQ(fit.compute(m.vertices, initial, some, subset), 0U);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) {
    const bool listed = std::find(subset.begin(), subset.end(), v) != subset.end();
    EXPECT_EQ(some[v], listed ? all[v] : Vec3(9, 9, 9)) << v;
  }
  // In place: out may be the initial normals.
  std::vector<Vec3> in_place = initial;
  (void)fit.compute(m.vertices, in_place, in_place);
  for (std::size_t v = 0; v < m.vertices.size(); ++v) EXPECT_EQ(in_place[v], all[v]) << v;
}

TEST(FittedNormals, KeepTheInitialNormalWhereTooFewNeighboursDetermineAFit) {
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  m.triangles = {{0, 1, 2}};
  const FittedNormals fit(3, m.triangles, 3);
  const std::vector<Vec3> initial(3, Vec3(0.0, 0.6, 0.8));
  std::vector<Vec3> out(3);
  EXPECT_EQ(fit.compute(m.vertices, initial, out), 3U);
  for (const Vec3& n : out) EXPECT_EQ(n, Vec3(0.0, 0.6, 0.8));
  // Every neighbour on one line: the fit is not determined across it either.
  TriangleMesh line;
  for (int i = 0; i < 8; ++i) line.vertices.emplace_back(i, 0.0, 0.0);
  for (int i = 0; i + 2 < 8; ++i) line.triangles.push_back({i, i + 1, i + 2});  // degenerate
  const FittedNormals fit_line(8, line.triangles, 4);
  std::vector<Vec3> up(8, Vec3::UnitZ()), out_line(8);
  EXPECT_EQ(fit_line.compute(line.vertices, up, out_line), 8U);
}

TEST(FittedNormals, RefuseABadSetUp) {
  const TriangleMesh m = grid(3);
  EXPECT_THROW(FittedNormals(m.vertices.size(), m.triangles, 0), std::invalid_argument);
  EXPECT_THROW(FittedNormals(4, m.triangles, 1), std::invalid_argument);  // index 8 ≥ 4
  const std::vector<std::array<int, 3>> negative{{0, -1, 2}};
  EXPECT_THROW(FittedNormals(3, negative, 1), std::invalid_argument);
}

}  // namespace
}  // namespace imp::host
