// imp param — the Discrete Exponential Map alone, on any OFF/PLY/OBJ surface mesh.
//
//   imp param --mesh bunny.off --seed 120 --radius 0.03 --out uv.csv
//
// Reads and checks the mesh (manifold, consistently oriented, connected, no degenerate face),
// computes angle-weighted vertex normals, runs the DEM from the seed out to the radius and writes
// one CSV row per reached vertex: index, u, v and the DEM's geodesic distance estimate |(u, v)|,
// all in the mesh's length unit.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "host/dem/discrete_exponential_map.hpp"
#include "host/dem/mesh_adjacency.hpp"
#include "host/surface/mesh_check.hpp"
#include "host/surface/mesh_io.hpp"
#include "host/surface/vertex_normals.hpp"
#include "tools/imp/command.hpp"

namespace imp::cli {
namespace {

constexpr const char* kHelp =
    "usage: imp param --mesh FILE --seed V --radius R [--out FILE] [--axis X,Y,Z]\n"
    "\n"
    "Runs the Discrete Exponential Map (Schmidt et al. 2006, as used for the SCS/DCS of the\n"
    "planner) on a triangle surface mesh and writes the normal coordinates of every vertex\n"
    "within the radius as CSV.\n"
    "\n"
    "options:\n"
    "  --mesh FILE     surface mesh: .off, .ply (ASCII or binary little-endian) or .obj;\n"
    "                  polygons are fan-triangulated. It must be edge- and vertex-manifold,\n"
    "                  consistently oriented, connected and free of degenerate faces.\n"
    "  --seed V        index of the seed vertex (0-based, as in the file); its coordinates\n"
    "                  are (0, 0).\n"
    "  --radius R      geodesic radius of the map, in the mesh's length unit (> 0, or 'inf'\n"
    "                  for the whole mesh). Vertices whose DEM distance exceeds R are left out.\n"
    "  --out FILE      CSV to write (default '-': standard output). Columns:\n"
    "                  vertex,u,v,distance (distance = |(u, v)|, the DEM's geodesic estimate).\n"
    "  --axis X,Y,Z    direction projected onto the seed's tangent plane to give the u axis\n"
    "                  (default 1,0,0; when that is within ~6 degrees of the seed normal and\n"
    "                  --axis is not given, 0,1,0 is used instead and a note is printed).\n"
    "  -h, --help      this text.\n"
    "\n"
    "The normals are the angle-weighted vertex normals of the mesh, on the side from which its\n"
    "faces are counter-clockwise; the map is counter-clockwise seen from that side.\n";

struct Options {
  std::string mesh;
  long long seed = -1;
  double radius = std::numeric_limits<double>::quiet_NaN();
  std::string out = "-";
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  bool axis_given = false;
};

double parse_number(const ArgReader& args, std::string_view option, const std::string& text) {
  if (text == "inf" || text == "+inf") return std::numeric_limits<double>::infinity();
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || std::isnan(value)) {
    args.fail(std::string(option) + ": '" + text + "' is not a number");
  }
  return value;
}

long long parse_index(const ArgReader& args, std::string_view option, const std::string& text) {
  std::size_t used = 0;
  long long value = -1;
  try {
    value = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) {
    args.fail(std::string(option) + ": '" + text + "' is not an integer");
  }
  if (value < 0) args.fail(std::string(option) + ": " + text + " must not be negative");
  return value;
}

Eigen::Vector3d parse_axis(const ArgReader& args, const std::string& text) {
  Eigen::Vector3d v;
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t comma = text.find(',', start);
    if ((k < 2) != (comma != std::string::npos)) {
      args.fail("--axis: '" + text + "' is not three comma-separated numbers X,Y,Z");
    }
    v[k] = parse_number(args, "--axis", text.substr(start, k < 2 ? comma - start : std::string::npos));
    start = comma + 1;
  }
  if (!v.allFinite() || !(v.norm() > 0.0)) {
    args.fail("--axis: '" + text + "' must be a finite, non-zero vector");
  }
  return v;
}

Options parse(int argc, char** argv, bool& help) {
  Options o;
  help = false;
  bool have_radius = false;
  ArgReader args(argc, argv, "imp param");
  while (args.next()) {
    if (args.help()) {
      help = true;
      return o;
    }
    if (args.is("--mesh")) {
      o.mesh = args.value();
    } else if (args.is("--seed")) {
      o.seed = parse_index(args, "--seed", args.value());
    } else if (args.is("--radius")) {
      o.radius = parse_number(args, "--radius", args.value());
      have_radius = true;
    } else if (args.is("--out")) {
      o.out = args.value();
    } else if (args.is("--axis")) {
      o.axis = parse_axis(args, args.value());
      o.axis_given = true;
    } else {
      args.unknown();
    }
  }
  if (o.mesh.empty()) args.fail("--mesh FILE is required");
  if (o.seed < 0) args.fail("--seed V is required");
  if (!have_radius) args.fail("--radius R is required");
  if (!(o.radius > 0.0)) {
    args.fail("--radius: " + std::to_string(o.radius) + " must be positive (or 'inf')");
  }
  if (o.out.empty()) args.fail("--out: empty file name");
  return o;
}

int run_param(int argc, char** argv) {
  bool help = false;
  const Options o = parse(argc, argv, help);
  if (help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const host::SurfaceMeshFile input = host::read_surface_mesh(o.mesh);
  host::check_surface_mesh(input.mesh, input.source);  // connected, manifold, oriented
  const std::size_t n = input.mesh.vertices.size();
  if (o.seed >= static_cast<long long>(n)) {
    throw std::invalid_argument("--seed " + std::to_string(o.seed) + ": " + o.mesh + " has " +
                                std::to_string(n) + " vertices (valid seeds: 0.." +
                                std::to_string(n == 0 ? 0 : n - 1) + ")");
  }
  const auto seed = static_cast<std::size_t>(o.seed);
  std::vector<Eigen::Vector3d> normals(n);
  host::compute_vertex_normals(input.mesh, normals);
  if (!(normals[seed].norm() > 0.5)) {
    throw std::invalid_argument("--seed " + std::to_string(o.seed) + ": " +
                                input.source.where_vertex(static_cast<int>(seed)) +
                                " belongs to no face, so it has no normal");
  }
  Eigen::Vector3d axis = o.axis.normalized();
  const double axis_in_plane = (axis - normals[seed] * normals[seed].dot(axis)).norm();
  if (axis_in_plane < 0.1) {
    if (o.axis_given) {
      throw std::invalid_argument("--axis: the direction is within ~6 degrees of the normal at "
                                  "the seed; choose another one");
    }
    axis = Eigen::Vector3d::UnitY();
    std::fprintf(stderr, "imp param: note: +x is along the seed normal, using +y as the u axis\n");
  }

  const dem::MeshAdjacency adjacency(n, input.mesh.triangles);
  dem::DemWorkspace workspace(n);
  const auto status =
      dem::compute_dem(adjacency, input.mesh.vertices, normals,
                       {static_cast<std::uint32_t>(seed), axis}, o.radius, workspace);
  if (status != dem::DemStatus::kOk) {
    throw std::runtime_error("the DEM failed: " + std::string(dem::to_string(status)) + " at " +
                             input.source.where_vertex(static_cast<int>(workspace.failed_vertex())));
  }

  std::FILE* out = stdout;
  if (o.out != "-") {
    out = std::fopen(o.out.c_str(), "w");
    if (out == nullptr) {
      throw std::runtime_error("--out: cannot open '" + o.out + "' for writing: " +
                               std::strerror(errno));
    }
  }
  std::fprintf(out, "vertex,u,v,distance\n");
  for (std::size_t v = 0; v < n; ++v) {
    if (!workspace.reached(v)) continue;
    const Eigen::Vector2d uv = workspace.uv()[v];
    std::fprintf(out, "%zu,%.9g,%.9g,%.9g\n", v, uv.x(), uv.y(), uv.norm());
  }
  const bool write_failed = std::ferror(out) != 0;
  if (out != stdout && std::fclose(out) != 0) {
    throw std::runtime_error("--out: writing '" + o.out + "' failed");
  }
  if (write_failed) throw std::runtime_error("--out: writing '" + o.out + "' failed");
  std::fprintf(stderr, "imp param: %zu of %zu vertices within radius %g of vertex %zu%s%s\n",
               workspace.reached_count(), n, o.radius, seed, o.out == "-" ? "" : ", wrote ",
               o.out == "-" ? "" : o.out.c_str());
  return 0;
}

const Registrar kRegistrar{Command{"param",
                                   "Discrete Exponential Map (u, v) of a surface mesh "
                                   "around a seed vertex, as CSV",
                                   &run_param}};

}  // namespace
}  // namespace imp::cli
