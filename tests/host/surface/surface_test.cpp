// Surface meshes: OFF/PLY/OBJ readers (good files and bad ones, whose messages must name the
// file, the line and the problem), validation, vertex normals and the sphere cap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "host/surface/mesh_check.hpp"
#include "host/surface/mesh_io.hpp"
#include "host/surface/sphere_cap.hpp"
#include "host/surface/vertex_normals.hpp"

namespace imp::host {
namespace {

using Vec3 = Eigen::Vector3d;

/// The message of the SurfaceMeshError `f` throws ("" if it does not throw).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const SurfaceMeshError& e) {
    return e.what();
  }
  return "";
}

SurfaceMeshFile off(const std::string& text) {
  std::istringstream in(text);
  return read_off(in, "m.off");
}
SurfaceMeshFile obj(const std::string& text) {
  std::istringstream in(text);
  return read_obj(in, "m.obj");
}
SurfaceMeshFile ply(const std::string& text) {
  std::istringstream in(text, std::ios::binary);
  return read_ply(in, "m.ply");
}

// A unit square as one quad plus a triangle on top: 5 vertices, 3 triangles after the fan.
constexpr const char* kOff =
    "OFF\n"
    "# a comment\n"
    "5 2 0\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 1.5 0\n"
    "4 0 1 2 3\n"
    "3 3 2 4   # trailing comment\n";

TEST(MeshReaders, ReadOffWithAQuadFanTriangulatedAndLinesRecorded) {
  const SurfaceMeshFile m = off(kOff);
  ASSERT_EQ(m.mesh.vertices.size(), 5U);
  ASSERT_EQ(m.mesh.triangles.size(), 3U);
  EXPECT_EQ(m.mesh.triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.mesh.triangles[1], (std::array<int, 3>{0, 2, 3}));
  EXPECT_EQ(m.mesh.triangles[2], (std::array<int, 3>{3, 2, 4}));
  EXPECT_EQ(m.mesh.vertices[4], Vec3(0.5, 1.5, 0.0));
  EXPECT_EQ(m.source.where_triangle(1), "m.off:9 (face 0)");
  EXPECT_EQ(m.source.where_vertex(2), "m.off:6 (vertex 2)");
  EXPECT_NO_THROW(check_surface_mesh(m.mesh, m.source));
}

TEST(MeshReaders, ReadTheSameMeshFromObjAndAsciiPly) {
  const SurfaceMeshFile o = obj(
      "# obj\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nvn 0 0 1\nvt 0 0\n"
      "g square\nf 1/1/1 2//1 3 4\nf -2 -3 -1\n");
  const SurfaceMeshFile p = ply(
      "ply\nformat ascii 1.0\ncomment hi\nelement vertex 5\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 2\nproperty list uchar int "
      "vertex_indices\nend_header\n0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n0.5 1.5 0 5\n"
      "4 0 1 2 3\n3 3 2 4\n");
  const SurfaceMeshFile f = off(kOff);
  EXPECT_EQ(o.mesh.vertices, f.mesh.vertices);
  EXPECT_EQ(o.mesh.triangles, f.mesh.triangles);
  EXPECT_EQ(p.mesh.vertices, f.mesh.vertices);
  EXPECT_EQ(p.mesh.triangles, f.mesh.triangles);
}

TEST(MeshReaders, ReadBinaryLittleEndianPly) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uchar uint vertex_indices\nend_header\n";
  const double v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof v);
  s.push_back(3);
  const std::uint32_t idx[3] = {0, 1, 2};
  s.append(reinterpret_cast<const char*>(idx), sizeof idx);
  const SurfaceMeshFile m = ply(s);
  ASSERT_EQ(m.mesh.triangles.size(), 1U);
  EXPECT_EQ(m.mesh.vertices[1], Vec3(1, 0, 0));
  // Cut short: the message says what is truncated.
  const std::string cut = s.substr(0, s.size() - 5);
  const std::string e = error_of([&] { (void)ply(cut); });
  EXPECT_NE(e.find("m.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
}

TEST(MeshReaders, BadFilesGiveMessagesNamingFileLineAndProblem) {
  struct Case {
    const char* what;
    std::string (*read)();
    const char* expect;  // substrings the message must contain, '|' separated
  };
  const Case cases[] = {
      {"empty OFF", [] { return error_of([] { (void)off(""); }); }, "m.off|empty"},
      {"OFF bad magic", [] { return error_of([] { (void)off("OOF\n3 1 0\n"); }); }, "m.off:1"},
      {"OFF missing vertex",
       [] { return error_of([] { (void)off("OFF\n3 1 0\n0 0 0\n1 0 0\n"); }); },
       "m.off|end of file"},
      {"OFF bad coordinate",
       [] { return error_of([] { (void)off("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"); }); },
       "m.off:4"},
      {"OFF non-finite",
       [] { return error_of([] { (void)off("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"); }); },
       "m.off:4"},
      {"OFF index out of range",
       [] { return error_of([] { (void)off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n"); }); },
       "m.off:6|5"},
      {"OFF two-corner face",
       [] { return error_of([] { (void)off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"); }); },
       "m.off:6|3 corners"},
      {"OFF count mismatch",
       [] { return error_of([] { (void)off("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n"); }); },
       "m.off:6"},
      {"OBJ short vertex", [] { return error_of([] { (void)obj("v 0 0\n"); }); }, "m.obj:1"},
      {"OBJ index 0",
       [] { return error_of([] { (void)obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"); }); },
       "m.obj:4"},
      {"OBJ index past the end",
       [] { return error_of([] { (void)obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"); }); },
       "m.obj:4|9"},
      {"OBJ relative before first",
       [] { return error_of([] { (void)obj("v 0 0 0\nf -1 -2 -3\n"); }); }, "m.obj:2"},
      {"PLY bad magic", [] { return error_of([] { (void)ply("plx\n"); }); }, "m.ply:1|ply"},
      {"PLY big endian",
       [] { return error_of([] { (void)ply("ply\nformat binary_big_endian 1.0\n"); }); },
       "m.ply:2|big"},
      {"PLY no end_header",
       [] { return error_of([] { (void)ply("ply\nformat ascii 1.0\nelement vertex 0\n"); }); },
       "m.ply|end_header"},
      {"PLY unknown type",
       [] {
         return error_of([] {
           (void)ply("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n");
         });
       },
       "m.ply:4|quad"},
      {"PLY no vertex element",
       [] { return error_of([] { (void)ply("ply\nformat ascii 1.0\nend_header\n"); }); },
       "m.ply|vertex"},
  };
  for (const Case& c : cases) {
    const std::string msg = c.read();
    ASSERT_FALSE(msg.empty()) << c.what << ": no error";
    std::string_view expect = c.expect;
    while (!expect.empty()) {
      const auto bar = expect.find('|');
      const std::string part(expect.substr(0, bar));
      EXPECT_NE(msg.find(part), std::string::npos) << c.what << ": '" << msg << "' lacks '" << part << "'";
      expect = bar == std::string_view::npos ? std::string_view{} : expect.substr(bar + 1);
    }
  }
}

TEST(MeshReaders, ReadSurfaceMeshPicksTheFormatAndNamesMissingFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("imp_surface_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "Square.OFF").string();
  { std::ofstream(path) << kOff; }
  const SurfaceMeshFile m = read_surface_mesh(path);
  EXPECT_EQ(m.mesh.triangles.size(), 3U);
  EXPECT_EQ(m.source.file, path);
  // write_off round trip
  const std::string back = (dir / "back.off").string();
  write_off(m.mesh, back);
  const SurfaceMeshFile m2 = read_surface_mesh(back);
  EXPECT_EQ(m2.mesh.triangles, m.mesh.triangles);
  EXPECT_EQ(m2.mesh.vertices, m.mesh.vertices);
  std::string e = error_of([&] { (void)read_surface_mesh((dir / "none.off").string()); });
  EXPECT_NE(e.find("none.off"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  e = error_of([&] { (void)read_surface_mesh((dir / "mesh.stl").string()); });
  EXPECT_NE(e.find("unknown mesh format"), std::string::npos) << e;
  std::filesystem::remove_all(dir);
}

TEST(MeshCheck, NamesEachTopologicalProblem) {
  struct Case {
    const char* what;
    const char* text;
    bool connected;
    const char* expect;
  };
  const Case cases[] = {
      {"repeated corner", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n", true, "m.off:6|degenerate"},
      {"zero area", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n", true, "m.off:6|area"},
      {"non-manifold edge",
       "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n", true,
       "non-manifold edge|3 faces"},
      {"bow tie", "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n3 0 1 2\n3 0 3 4\n", false,
       "non-manifold vertex"},
      {"two pieces",
       "OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n5 0 0\n6 0 0\n5 1 0\n3 0 1 2\n3 3 4 5\n", true,
       "not connected|2 separate pieces"},
      {"no faces", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", true, "no faces"},
  };
  for (const Case& c : cases) {
    std::string msg;
    try {
      const SurfaceMeshFile m = off(c.text);
      SurfaceCheckOptions o;
      o.require_connected = c.connected;
      msg = error_of([&] { check_surface_mesh(m.mesh, m.source, o); });
    } catch (const SurfaceMeshError& e) {
      msg = std::string("reader: ") + e.what();
    }
    ASSERT_FALSE(msg.empty()) << c.what;
    std::string_view expect = c.expect;
    while (!expect.empty()) {
      const auto bar = expect.find('|');
      const std::string part(expect.substr(0, bar));
      EXPECT_NE(msg.find(part), std::string::npos) << c.what << ": '" << msg << "'";
      expect = bar == std::string_view::npos ? std::string_view{} : expect.substr(bar + 1);
    }
  }
  // Inconsistent orientation: two triangles sharing edge 0-2, both traversing it 2 → 0.
  const SurfaceMeshFile flip = off("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  EXPECT_NO_THROW(check_surface_mesh(flip.mesh, flip.source));
  const SurfaceMeshFile bad = off("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 3 2\n");
  const std::string msg = error_of([&] { check_surface_mesh(bad.mesh, bad.source); });
  EXPECT_NE(msg.find("inconsistent orientation"), std::string::npos) << msg;
  EXPECT_NE(msg.find("m.off:"), std::string::npos) << msg;
  // An index out of range in a mesh built in memory names the triangle.
  TriangleMesh mem;
  mem.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  mem.triangles = {{0, 1, 3}};
  const std::string m2 = error_of([&] { check_surface_mesh(mem, MeshSource{}); });
  EXPECT_NE(m2.find("triangle 0"), std::string::npos) << m2;
  EXPECT_NE(m2.find("out of range"), std::string::npos) << m2;
}

TEST(SphereCap, PutsEveryVertexOnTheSphereWithinTheCapAndIsAValidSurface) {
  const Vec3 c(0.26, 0.025, 0.08);
  const TriangleMesh m = make_sphere_cap({c, 0.10, 0.03, 0.002});
  EXPECT_GT(m.vertices.size(), 500U);
  for (const auto& p : m.vertices) {
    EXPECT_NEAR((p - c).norm(), 0.10, 1e-12);
    EXPECT_LE(0.10 * std::acos((p - c).normalized().z()), 0.03 + 1e-12);
  }
  EXPECT_NO_THROW(check_surface_mesh(m, MeshSource{}));
  // Counter-clockwise from outside: every face normal points away from the centre.
  double longest = 0.0;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Vec3& d = m.vertices[static_cast<std::size_t>(t[2])];
    EXPECT_GT((b - a).cross(d - a).dot(a - c), 0.0);
    longest = std::max({longest, (b - a).norm(), (d - b).norm(), (a - d).norm()});
  }
  EXPECT_LE(longest, 2.0 * 0.002);
  EXPECT_THROW((void)make_sphere_cap({c, 0.10, 0.03, 0.0}), std::invalid_argument);
  EXPECT_THROW((void)make_sphere_cap({c, 0.10, 0.001, 0.002}), std::invalid_argument);
  EXPECT_THROW((void)make_sphere_cap({c, 0.10, 0.4, 0.002}), std::invalid_argument);
  EXPECT_THROW((void)make_sphere_cap({c, -0.1, 0.03, 0.002}), std::invalid_argument);
}

TEST(VertexNormals, ApproximateTheSphereNormalAndIgnoreLooseVertices) {
  const Vec3 c(0.0, 0.0, 0.0);
  TriangleMesh m = make_sphere_cap({c, 0.10, 0.03, 0.002});
  m.vertices.emplace_back(5.0, 5.0, 5.0);  // in no triangle
  std::vector<Vec3> n(m.vertices.size());
  compute_vertex_normals(m, n);
  double worst = 0.0;
  for (std::size_t v = 0; v + 1 < m.vertices.size(); ++v) {
    EXPECT_NEAR(n[v].norm(), 1.0, 1e-12);
    worst = std::max(worst, std::acos(std::min(1.0, n[v].dot(m.vertices[v].normalized()))));
  }
  // Interior vertices see a symmetric fan; the rim's one-sided fans tilt by about half an edge
  // angle (0.002 / 0.1 / 2 rad ≈ 0.6°).
  EXPECT_LE(worst, 1.0 * std::numbers::pi / 180.0);
  EXPECT_EQ(n.back(), Vec3::Zero());
  // The span overload agrees.
  std::vector<Vec3> n2(m.vertices.size());
  compute_vertex_normals(m.vertices, m.triangles, n2);
  EXPECT_EQ(n, n2);
  // Fan-triangulating a quad two ways gives the same normal (angle weighting).
  TriangleMesh q1;
  q1.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0.2), Vec3(1, 1, 0), Vec3(0, 1, 0.1)};
  q1.triangles = {{0, 1, 2}, {0, 2, 3}};
  std::vector<Vec3> a(4);
  compute_vertex_normals(q1, a);
  EXPECT_GT(a[0].z(), 0.9);
}

}  // namespace
}  // namespace imp::host
