#include "host/mesh/object_mesh.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "host/mesh/mesh_files.hpp"

namespace imp::host {
namespace {

TEST(ObjectMesh, DefaultIsTheBuiltInHemisphereWithAFixedBase) {
  const ObjectMeshConfig c;
  const TetMesh m = build_object_mesh(c);
  EXPECT_EQ(m.tet_count(), 2048u);
  std::size_t on_base = 0;
  for (std::size_t i = 0; i < m.node_count(); ++i) {
    if (std::abs(m.nodes[i].z()) < 1e-12) {
      ++on_base;
      EXPECT_EQ(m.fixed[i], 1) << "node " << i;
    } else {
      EXPECT_EQ(m.fixed[i], 0) << "node " << i;
    }
  }
  EXPECT_EQ(m.fixed_count(), on_base);
}

TEST(ObjectMesh, LoadsAFileAndFixesTheBasePlaneWithoutAMarker) {
  ObjectMeshConfig built;
  built.edge_length_m = 0.035;
  TetMesh m = build_object_mesh(built);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("imp_object_mesh_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string base = (dir / "dome").string();
  m.fixed.assign(m.node_count(), 0);  // saved without flags: marker 0 everywhere
  save_tetgen(m, base);
  ObjectMeshConfig c;
  c.file = base + ".node";
  const TetMesh loaded = build_object_mesh(c);
  EXPECT_EQ(loaded.tet_count(), m.tet_count());
  EXPECT_EQ(loaded.fixed_count(), build_object_mesh(built).fixed_count());
  c.file = (dir / "missing.msh").string();
  try {
    (void)build_object_mesh(c);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const MeshFileError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.msh"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(ObjectMesh, PoseAppliesPositionAndRollPitchYaw) {
  ObjectMeshConfig c;
  c.position_m = {0.1, 0.2, 0.3};
  c.rpy_deg = {0.0, 0.0, 90.0};
  const Eigen::Isometry3d t = object_pose(c);
  const Eigen::Vector3d p = t * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(p.x(), 0.1, 1e-12);
  EXPECT_NEAR(p.y(), 1.2, 1e-12);
  EXPECT_NEAR(p.z(), 0.3, 1e-12);
}

TEST(ObjectMesh, ConfigReportsOutOfRangeValues) {
  ObjectMeshConfig c;
  EXPECT_THROW(
      config::load_string("radius = -0.1\n", "o.toml", [&](config::Section& s) { bind(s, c); }),
      config::ConfigError);
  config::load_string("radius = 0.12\nposition = [0.0, 0.0, 0.1]\n", "o.toml",
                      [&](config::Section& s) { bind(s, c); });
  EXPECT_EQ(c.radius_m, 0.12);
  EXPECT_EQ(c.position_m[2], 0.1);
}

}  // namespace
}  // namespace imp::host
