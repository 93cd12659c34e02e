#include "host/mesh/object_mesh.hpp"
#include <algorithm>

#include <cmath>
#include <numbers>

#include "host/mesh/hemisphere_mesher.hpp"
#include "host/mesh/mesh_files.hpp"

namespace imp::host {

void bind(config::Section& s, ObjectMeshConfig& c) {
  s.string("file", c.file,
           "tetrahedral mesh file (.msh, .node or .ele); empty: the built-in solid hemisphere",
           true);
  s.integer_as("fixed_marker", c.fixed_marker, {-1, 1'000'000'000},
               "TetGen boundary marker / Gmsh physical tag of the fixed nodes; -1: the nodes on "
               "the plane z = 0 of the mesh frame");
  s.number("radius", c.radius_m, {1e-3, 10.0}, "m", "built-in hemisphere radius");
  s.number("edge_length", c.edge_length_m, {1e-4, 10.0}, "m",
           "built-in hemisphere target mean edge length");
  s.numbers("position", c.position_m, {-100.0, 100.0}, "m",
            "origin of the mesh frame in the robot base frame (hemisphere: base centre)");
  s.numbers("rpy", c.rpy_deg, {-360.0, 360.0}, "deg",
            "roll, pitch, yaw of the mesh frame, R = Rz(yaw) Ry(pitch) Rx(roll)");
}

TetMesh build_object_mesh(const ObjectMeshConfig& c) {
  if (c.file.empty()) {
    HemisphereSpec spec;
    spec.radius_m = c.radius_m;
    spec.edge_length_m = c.edge_length_m;
    return mesh_solid_hemisphere(spec);
  }
  MeshLoadOptions options;
  options.fixed_marker = c.fixed_marker;
  options.fixed_physical_tag = c.fixed_marker;
  TetMesh mesh = load_tet_mesh(c.file, options);
  if (c.fixed_marker < 0) {
    double extent = 0.0;
    for (const auto& p : mesh.nodes)
      extent = std::max(extent, p.cwiseAbs().maxCoeff());
    (void)mark_fixed_on_plane(mesh, Eigen::Vector3d::UnitZ(), 0.0, 1e-6 * extent);
  }
  return mesh;
}

Eigen::Isometry3d object_pose(const ObjectMeshConfig& c) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(c.rpy_deg[2] * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(c.rpy_deg[1] * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(c.rpy_deg[0] * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(c.position_m[0], c.position_m[1], c.position_m[2]);
  return t;
}

}  // namespace imp::host
