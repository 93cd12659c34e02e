#include "host/mesh/tet_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace imp::host {
namespace {

TetMesh unit_corner() {
  TetMesh m;
  m.nodes = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.tets = {{0, 1, 2, 3}};
  m.fixed = {0, 0, 0, 0};
  return m;
}

TEST(TetMesh, SignedVolumeOfTheUnitCornerIsOneSixth) {
  const TetMesh m = unit_corner();
  EXPECT_DOUBLE_EQ(signed_volume(m, 0), 1.0 / 6.0);
  TetMesh swapped = m;
  std::swap(swapped.tets[0][2], swapped.tets[0][3]);
  EXPECT_DOUBLE_EQ(signed_volume(swapped, 0), -1.0 / 6.0);
}

TEST(TetMesh, CheckNamesEachKindOfBadTet) {
  TetMesh m = unit_corner();
  EXPECT_EQ(check_tet(m, 0), TetProblem::kOk);
  m.tets[0] = {0, 1, 3, 2};
  EXPECT_EQ(check_tet(m, 0), TetProblem::kInverted);
  m.tets[0] = {0, 1, 2, 4};
  EXPECT_EQ(check_tet(m, 0), TetProblem::kIndexOutOfRange);
  m.tets[0] = {0, 1, 1, 3};
  EXPECT_EQ(check_tet(m, 0), TetProblem::kRepeatedIndex);
  m.tets[0] = {0, 1, 2, 3};
  m.nodes[3] = {0.5, 0.5, 1e-9};
  EXPECT_EQ(check_tet(m, 0), TetProblem::kDegenerate);
}

TEST(TetMesh, ValidateMessageNamesTheMeshAndTheTet) {
  TetMesh m = unit_corner();
  m.nodes.push_back({1, 1, 1});
  m.fixed.push_back(0);
  m.tets.push_back({1, 2, 4, 3});  // inverted: det(b-a, c-a, d-a) < 0
  try {
    validate(m, "balloon.msh");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("balloon.msh: tetrahedron 1"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("inverted"), std::string::npos) << e.what();
  }
}

TEST(TetMesh, QualityOfTheRegularTetIsOne) {
  TetMesh m;
  m.nodes = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  m.tets = {{0, 1, 2, 3}};
  if (signed_volume(m, 0) < 0) std::swap(m.tets[0][2], m.tets[0][3]);
  m.fixed.assign(4, 0);
  const TetQuality q = measure_quality(m);
  EXPECT_NEAR(q.min_radius_ratio, 1.0, 1e-12);
  const double dihedral = std::acos(1.0 / 3.0) * 180.0 / M_PI;  // 70.53°
  EXPECT_NEAR(q.min_dihedral_deg, dihedral, 1e-9);
  EXPECT_NEAR(q.max_dihedral_deg, dihedral, 1e-9);
  EXPECT_NEAR(q.mean_edge_m, 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(q.total_volume_m3, 8.0 / 3.0, 1e-12);
}

TEST(TetMesh, PlaneRuleFixesOnlyNodesOnThePlane) {
  TetMesh m = unit_corner();
  EXPECT_EQ(mark_fixed_on_plane(m, {0, 0, 2}, 0.0, 1e-9), 3u);
  EXPECT_EQ(m.fixed[3], 0);
  EXPECT_THROW(mark_fixed_on_plane(m, {0, 0, 0}, 0.0, 1e-9), std::invalid_argument);
}

}  // namespace
}  // namespace imp::host
