#include "shared/geometry/mesh_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/support/patch_fixtures.hpp"

namespace imp::geo {
namespace {

class MeshModel : public ::testing::Test {
 protected:
  void SetUp() override { f_ = test::make_grid_patch(6, 5, 0.05, 0.3, 7); }
  std::unique_ptr<test::PatchFixture> f_;
};

TEST_F(MeshModel, ValidFixturesPass) {
  EXPECT_TRUE(validate_topology(f_->topology).ok());
  EXPECT_TRUE(validate_state(f_->topology, f_->state).ok());
  auto cap = test::make_sphere_cap_patch(0.10, 0.03, 0.004, Vec3(0.26, 0.025, 0.08));
  EXPECT_TRUE(validate_topology(cap->topology).ok());
  EXPECT_TRUE(validate_state(cap->topology, cap->state).ok());
}

TEST_F(MeshModel, RejectsCountsOutsideCapacity) {
  f_->topology.vertex_count = kMaxVertices + 1;
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kVertexCountOutOfRange);
  f_->topology.vertex_count = 42;
  f_->topology.triangle_count = 0;
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kTriangleCountOutOfRange);
}

TEST_F(MeshModel, RejectsIndexOutOfRangeAndNamesTheTriangle) {
  f_->topology.triangles[5][1] = static_cast<VertexIndex>(f_->topology.vertex_count);
  const Validation v = validate_topology(f_->topology);
  EXPECT_EQ(v.error, MeshError::kIndexOutOfRange);
  EXPECT_EQ(v.element, 5u);
}

TEST_F(MeshModel, RejectsRepeatedIndex) {
  f_->topology.triangles[3][2] = f_->topology.triangles[3][0];
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kRepeatedIndex);
}

TEST_F(MeshModel, RejectsNonFiniteCanonicalCoordinates) {
  f_->topology.uv_scs[4].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kNonFinite);
}

TEST_F(MeshModel, RejectsDegenerateAndFoldedScsTriangles) {
  auto& t = f_->topology;
  const auto tri = t.triangles[0];
  t.uv_scs[tri[2]] = 0.5 * (t.uv_scs[tri[0]] + t.uv_scs[tri[1]]);  // collinear
  EXPECT_EQ(validate_topology(t).error, MeshError::kDegenerateScs);
  f_ = test::make_grid_patch(6, 5, 0.05, 0.3, 7);
  std::swap(f_->topology.triangles[2][0], f_->topology.triangles[2][1]);  // clockwise
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kFoldedScs);
}

TEST_F(MeshModel, RejectsNonManifoldEdge) {
  // A third, counter-clockwise triangle on an interior edge: its apex is the centroid of one of
  // the edge's triangles, on the same side as that triangle's apex.
  auto& t = f_->topology;
  const std::uint32_t k = 30;  // in the middle of the 6 × 5 grid: all its edges are interior
  const auto tri = t.triangles[k];
  const auto apex = static_cast<VertexIndex>(t.vertex_count);
  t.uv_scs[apex] = (t.uv_scs[tri[0]] + t.uv_scs[tri[1]] + t.uv_scs[tri[2]]) / 3.0;
  t.vertex_count += 1;
  t.triangles[t.triangle_count] = {tri[0], tri[1], apex};
  t.principal_tangent_scs[t.triangle_count] = Vec2::UnitX();
  t.triangle_count += 1;
  EXPECT_EQ(validate_topology(t).error, MeshError::kNonManifoldEdge);
}

TEST_F(MeshModel, RejectsUnusedVertexAndBadTangent) {
  auto t = f_->topology;
  t.vertex_count += 1;
  t.uv_scs[t.vertex_count - 1] = Vec2(1, 1);
  EXPECT_EQ(validate_topology(t).error, MeshError::kUnusedVertex);
  f_->topology.principal_tangent_scs[1] = Vec2(0.5, 0.0);
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kBadTangent);
}

TEST_F(MeshModel, RejectsSeedOutOfRange) {
  f_->topology.seed_vertex = f_->topology.vertex_count;
  EXPECT_EQ(validate_topology(f_->topology).error, MeshError::kSeedOutOfRange);
}

TEST_F(MeshModel, StateChecksCountsFinitenessNormalsAndTriangles) {
  PatchState s = f_->state;
  s.vertex_count -= 1;
  EXPECT_EQ(validate_state(f_->topology, s).error, MeshError::kCountMismatch);
  s = f_->state;
  s.position[3].z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(validate_state(f_->topology, s).error, MeshError::kNonFinite);
  s = f_->state;
  s.normal[3] *= 1.1;
  EXPECT_EQ(validate_state(f_->topology, s).error, MeshError::kBadNormal);
  s = f_->state;
  const auto tri = f_->topology.triangles[7];
  s.position[tri[1]] = s.position[tri[0]];
  const Validation v = validate_state(f_->topology, s);
  EXPECT_EQ(v.error, MeshError::kDegeneratePhysical);
  s = f_->state;
  s.uv_dcs[tri[2]] = 0.5 * (s.uv_dcs[tri[0]] + s.uv_dcs[tri[1]]);
  EXPECT_EQ(validate_state(f_->topology, s).error, MeshError::kDegenerateDcs);
  s = f_->state;
  // Mirror the DCS: every triangle becomes clockwise.
  for (std::uint32_t i = 0; i < s.vertex_count; ++i) s.uv_dcs[i].x() *= -1.0;
  EXPECT_EQ(validate_state(f_->topology, s).error, MeshError::kFoldedDcs);
}

TEST(MeshModelNames, EveryErrorHasAName) {
  for (int e = 0; e <= static_cast<int>(MeshError::kBadNormal); ++e) {
    EXPECT_NE(to_string(static_cast<MeshError>(e)), "unknown mesh error") << e;
  }
}

}  // namespace
}  // namespace imp::geo
