#include "host/mesh/mesh_files.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "host/mesh/hemisphere_mesher.hpp"
#include "host/mesh/surface_extraction.hpp"

namespace imp::host {
namespace {

const std::string kFixtures = IMP_MESH_FIXTURES;

/// The message of the MeshFileError `f` throws, or "" if it does not throw one.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const MeshFileError& e) {
    return e.what();
  }
  return "";
}

void expect_same(const TetMesh& a, const TetMesh& b) {
  ASSERT_EQ(a.node_count(), b.node_count());
  ASSERT_EQ(a.tet_count(), b.tet_count());
  for (std::size_t i = 0; i < a.node_count(); ++i) {
    EXPECT_EQ(a.nodes[i], b.nodes[i]) << "node " << i;
    EXPECT_EQ(a.fixed[i], b.fixed[i]) << "node " << i;
  }
  for (std::size_t i = 0; i < a.tet_count(); ++i)
    EXPECT_EQ(a.tets[i], b.tets[i]) << "tet " << i;
}

const char* kNode = "4 3 0 1\n1 0 0 0 5\n2 1 0 0 5\n3 0 1 0 0\n4 0 0 1 0\n";
const char* kEle = "1 4 0\n1 1 2 3 4\n";

// ---------------- TetGen ----------------

TEST(TetgenFiles, FixtureFromTetgenLoadsAsAValidUnitCube) {
  const TetMesh m = load_tetgen(kFixtures + "/cube_tetgen");
  EXPECT_EQ(m.node_count(), 50u);
  EXPECT_EQ(m.tet_count(), 68u);
  EXPECT_NO_THROW(validate(m, "cube_tetgen"));
  EXPECT_NEAR(measure_quality(m).total_volume_m3, 1.0, 1e-12);
}

TEST(TetgenFiles, OneBasedIndicesCommentsAndMarkersAreRead) {
  const TetMesh m = parse_tetgen(std::string("# comment\n") + kNode, "a.node", kEle, "a.ele",
                                 {.fixed_marker = 5});
  ASSERT_EQ(m.node_count(), 4u);
  EXPECT_EQ(m.tets[0], (Tet{0, 1, 2, 3}));
  EXPECT_EQ(m.fixed, (std::vector<std::uint8_t>{1, 1, 0, 0}));
}

TEST(TetgenFiles, RoundTripIsExact) {
  HemisphereSpec spec;
  spec.centre_m = {0.26, 0.025, 0.08};
  spec.edge_length_m = 0.04;
  const TetMesh m = mesh_solid_hemisphere(spec);
  const TetMesh back =
      parse_tetgen(to_tetgen_node(m), "m.node", to_tetgen_ele(m), "m.ele", {.fixed_marker = 1});
  expect_same(m, back);
  const auto dir = std::filesystem::temp_directory_path() / "imp_mesh_files_test";
  std::filesystem::create_directories(dir);
  save_tetgen(m, (dir / "hemi").string());
  expect_same(m, load_tet_mesh((dir / "hemi.node").string(), {.fixed_marker = 1}));
}

TEST(TetgenFiles, BadPointCountNamesFileAndLine) {
  const std::string e = error_of([] {
    (void)parse_tetgen("5 3 0 1\n1 0 0 0 5\n2 1 0 0 5\n3 0 1 0 0\n4 0 0 1 0\n", "short.node", kEle,
                       "a.ele");
  });
  EXPECT_NE(e.find("short.node:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("4 of the 5 points"), std::string::npos) << e;
}

TEST(TetgenFiles, ExtraPointNamesFileAndLine) {
  const std::string e = error_of(
      [] { (void)parse_tetgen(std::string(kNode) + "5 1 1 1 0\n", "long.node", kEle, "a.ele"); });
  EXPECT_NE(e.find("long.node:6:"), std::string::npos) << e;
}

TEST(TetgenFiles, IndexOutOfRangeNamesFileAndLine) {
  const std::string e =
      error_of([] { (void)parse_tetgen(kNode, "a.node", "1 4 0\n1 1 2 3 5\n", "range.ele"); });
  EXPECT_NE(e.find("range.ele:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("node index 5 out of range [1, 4]"), std::string::npos) << e;
}

TEST(TetgenFiles, InvertedTetNamesFileAndLine) {
  const std::string e =
      error_of([] { (void)parse_tetgen(kNode, "a.node", "1 4 0\n\n1 1 2 4 3\n", "inv.ele"); });
  EXPECT_NE(e.find("inv.ele:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("inverted"), std::string::npos) << e;
}

TEST(TetgenFiles, DegenerateTetNamesFileAndLine) {
  const std::string e = error_of([] {
    (void)parse_tetgen("4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0.5 0.5 0\n", "flat.node",
                       "1 4 0\n0 0 1 2 3\n", "flat.ele");
  });
  EXPECT_NE(e.find("flat.ele:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("degenerate"), std::string::npos) << e;
}

TEST(TetgenFiles, QuadraticTetsAreUnsupported) {
  const std::string e =
      error_of([] { (void)parse_tetgen(kNode, "a.node", "1 10 0\n", "quad.ele"); });
  EXPECT_NE(e.find("quad.ele:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("10-node"), std::string::npos) << e;
}

TEST(TetgenFiles, GarbageNumberNamesTheField) {
  const std::string e = error_of([] {
    (void)parse_tetgen("4 3 0 0\n0 0 0 0\n1 1 x 0\n2 0 1 0\n3 0 0 1\n", "nan.node", kEle, "a.ele");
  });
  EXPECT_NE(e.find("nan.node:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("for y, found 'x'"), std::string::npos) << e;
}

TEST(TetgenFiles, MissingFileIsNamed) {
  const std::string e = error_of([] { (void)load_tetgen("/nonexistent/mesh"); });
  EXPECT_NE(e.find("/nonexistent/mesh.node:0: cannot open"), std::string::npos) << e;
}

// ---------------- Gmsh ----------------

TEST(GmshFiles, FixturesV22AndV41DescribeTheSameCube) {
  const MeshLoadOptions base{.fixed_physical_tag = 2};  // "base" = the face z = 0
  const TetMesh v2 = load_gmsh(kFixtures + "/cube_v22.msh", base);
  const TetMesh v4 = load_gmsh(kFixtures + "/cube_v41.msh", base);
  EXPECT_NO_THROW(validate(v2, "v2"));
  EXPECT_NO_THROW(validate(v4, "v4"));
  EXPECT_EQ(v2.tet_count(), v4.tet_count());
  EXPECT_GT(v2.tet_count(), 50u);
  EXPECT_NEAR(measure_quality(v2).total_volume_m3, 1.0, 1e-9);
  EXPECT_NEAR(measure_quality(v4).total_volume_m3, 1.0, 1e-9);
  for (const TetMesh* m : {&v2, &v4}) {
    ASSERT_GT(m->fixed_count(), 3u);
    for (std::size_t i = 0; i < m->node_count(); ++i) {
      EXPECT_EQ(m->fixed[i] != 0, std::abs(m->nodes[i].z()) < 1e-12) << "node " << i;
    }
  }
}

TEST(GmshFiles, RoundTripIsExactInBothVersions) {
  HemisphereSpec spec;
  spec.centre_m = {0.26, 0.025, 0.08};
  spec.edge_length_m = 0.04;
  const TetMesh m = mesh_solid_hemisphere(spec);
  for (GmshVersion v : {GmshVersion::kV2, GmshVersion::kV41}) {
    expect_same(m, parse_gmsh(to_gmsh(m, v, 7), "m.msh", {.fixed_physical_tag = 7}));
  }
  const auto path = std::filesystem::temp_directory_path() / "imp_mesh_files_test.msh";
  save_gmsh(m, path.string(), GmshVersion::kV41);
  expect_same(m, load_tet_mesh(path.string(), {.fixed_physical_tag = 100}));
}

const char* kMshHead = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
const char* kMshNodes = "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n$EndNodes\n";

TEST(GmshFiles, UnsupportedElementTypeNamesFileAndLine) {
  const std::string text = std::string(kMshHead) + kMshNodes +
                           "$Elements\n2\n1 4 2 1 1 1 2 3 4\n2 5 2 1 1 1 2 3 4 1 2 3 4\n"
                           "$EndElements\n";
  const std::string e = error_of([&] { (void)parse_gmsh(text, "hex.msh"); });
  EXPECT_NE(e.find("hex.msh:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("8-node hexahedron"), std::string::npos) << e;
}

TEST(GmshFiles, WrongElementCountNamesFileAndLine) {
  const std::string text =
      std::string(kMshHead) + kMshNodes + "$Elements\n2\n1 4 2 1 1 1 2 3 4\n$EndElements\n";
  const std::string e = error_of([&] { (void)parse_gmsh(text, "count.msh"); });
  EXPECT_NE(e.find("count.msh:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("found 1 of the 2 elements"), std::string::npos) << e;
}

TEST(GmshFiles, UndefinedNodeTagNamesFileAndLine) {
  const std::string text =
      std::string(kMshHead) + kMshNodes + "$Elements\n1\n1 4 2 1 1 1 2 3 9\n$EndElements\n";
  const std::string e = error_of([&] { (void)parse_gmsh(text, "tag.msh"); });
  EXPECT_NE(e.find("tag.msh:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("node tag 9 is not defined"), std::string::npos) << e;
}

TEST(GmshFiles, InvertedTetNamesFileAndLine) {
  const std::string text =
      std::string(kMshHead) + kMshNodes + "$Elements\n1\n1 4 2 1 1 1 2 4 3\n$EndElements\n";
  const std::string e = error_of([&] { (void)parse_gmsh(text, "inv.msh"); });
  EXPECT_NE(e.find("inv.msh:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("inverted"), std::string::npos) << e;
}

TEST(GmshFiles, BinaryAndOldVersionsAreRefusedWithReason) {
  EXPECT_NE(error_of([] {
              (void)parse_gmsh("$MeshFormat\n2.2 1 8\n", "bin.msh");
            }).find("bin.msh:2: binary"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              (void)parse_gmsh("$MeshFormat\n4.0 0 8\n", "old.msh");
            }).find("old.msh:2: unsupported .msh version 4.0"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_gmsh("hello\n", "text.msh"); }).find("text.msh:1:"),
            std::string::npos);
}

TEST(GmshFiles, V41NodeBlockOverflowNamesFileAndLine) {
  const std::string text =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 1 1\n3 1 0 2\n1\n2\n0 0 0\n1 0 0\n"
      "$EndNodes\n";
  const std::string e = error_of([&] { (void)parse_gmsh(text, "v4.msh"); });
  EXPECT_NE(e.find("v4.msh:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("more than the 1 nodes declared"), std::string::npos) << e;
}

TEST(GmshFiles, UnterminatedSectionIsReported) {
  const std::string text = std::string(kMshHead) + "$PhysicalNames\n1\n3 1 \"body\"\n";
  const std::string e = error_of([&] { (void)parse_gmsh(text, "cut.msh"); });
  EXPECT_NE(e.find("cut.msh:"), std::string::npos) << e;
  EXPECT_NE(e.find("unterminated section $PhysicalNames"), std::string::npos) << e;
}

}  // namespace
}  // namespace imp::host
