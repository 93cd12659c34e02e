// Shared parts of the mesh file readers and writers, and the TetGen format.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "host/mesh/line_reader.hpp"
#include "host/mesh/mesh_files.hpp"

namespace imp::host {
namespace detail {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshFileError(path, 0, "cannot open the file for reading");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw MeshFileError(path, 0, "read error");
  return os.str();
}

void check_tet_at(const TetMesh& mesh, std::size_t i, const std::string& file, int line) {
  const TetProblem p = check_tet(mesh, i);
  if (p == TetProblem::kOk) return;
  const Tet& t = mesh.tets[i];
  std::ostringstream os;
  os << "tetrahedron " << i << " (nodes " << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << t[3]
     << ", 0-based) ";
  switch (p) {
    case TetProblem::kIndexOutOfRange:
      os << "uses a node index out of range";
      break;
    case TetProblem::kRepeatedIndex:
      os << "uses the same node twice";
      break;
    case TetProblem::kNonFiniteNode:
      os << "has a non-finite node";
      break;
    case TetProblem::kInverted:
      os << "is inverted (negative volume)";
      break;
    case TetProblem::kDegenerate:
      os << "is degenerate (near-zero volume)";
      break;
    default:
      os << "is malformed";
      break;
  }
  throw MeshFileError(file, line, os.str());
}

}  // namespace detail

namespace {

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw MeshFileError(path, 0, "cannot open the file for writing");
  out << text;
  out.close();
  if (!out) throw MeshFileError(path, 0, "write error");
}
}  // namespace

TetMesh parse_tetgen(std::string_view node_text, std::string_view node_name,
                     std::string_view ele_text, std::string_view ele_name,
                     const MeshLoadOptions& options) {
  TetMesh mesh;
  detail::LineReader nodes(node_text, std::string(node_name), '#', true);
  nodes.require_line("the .node header '<#points> 3 <#attributes> <0|1 markers>'");
  const long long n = nodes.count("number of points", detail::kMaxMeshFileCount);
  const long long dim = nodes.integer("dimension");
  if (dim != 3) nodes.fail("dimension must be 3, found " + std::to_string(dim));
  const long long attributes = nodes.count("number of attributes", 1000);
  const long long markers = nodes.count("boundary marker flag", 1);
  nodes.end_of_line("the header");
  mesh.nodes.reserve(static_cast<std::size_t>(n));
  mesh.fixed.assign(static_cast<std::size_t>(n), 0);
  long long base = 0;
  for (long long i = 0; i < n; ++i) {
    if (!nodes.next()) {
      nodes.fail("unexpected end of file after " + std::to_string(i) + " of the " +
                 std::to_string(n) + " points the header declares");
    }
    const long long index = nodes.integer("point number");
    if (i == 0) {
      if (index != 0 && index != 1) nodes.fail("the first point must be numbered 0 or 1");
      base = index;
    } else if (index != base + i) {
      nodes.fail("point number " + std::to_string(index) + " out of sequence (expected " +
                 std::to_string(base + i) + ")");
    }
    Eigen::Vector3d p;
    p.x() = nodes.real("x");
    p.y() = nodes.real("y");
    p.z() = nodes.real("z");
    for (long long a = 0; a < attributes; ++a)
      (void)nodes.real("attribute");
    if (markers != 0) {
      const long long m = nodes.integer("boundary marker");
      if (options.fixed_marker >= 0 && m == options.fixed_marker) {
        mesh.fixed[static_cast<std::size_t>(i)] = 1;
      }
    }
    nodes.end_of_line("the point");
    mesh.nodes.push_back(p);
  }
  if (nodes.next()) {
    nodes.fail("more lines than the " + std::to_string(n) + " points the header declares");
  }

  detail::LineReader ele(ele_text, std::string(ele_name), '#', true);
  ele.require_line("the .ele header '<#tetrahedra> 4 <#attributes>'");
  const long long m = ele.count("number of tetrahedra", detail::kMaxMeshFileCount);
  const long long per = ele.integer("nodes per tetrahedron");
  if (per != 4) {
    ele.fail("unsupported element: " + std::to_string(per) +
             "-node tetrahedra (only linear 4-node tetrahedra are supported)");
  }
  const long long ele_attributes = ele.count("number of attributes", 1000);
  ele.end_of_line("the header");
  mesh.tets.reserve(static_cast<std::size_t>(m));
  long long ele_base = 0;
  for (long long i = 0; i < m; ++i) {
    if (!ele.next()) {
      ele.fail("unexpected end of file after " + std::to_string(i) + " of the " +
               std::to_string(m) + " tetrahedra the header declares");
    }
    const long long index = ele.integer("tetrahedron number");
    if (i == 0) {
      ele_base = index;
    } else if (index != ele_base + i) {
      ele.fail("tetrahedron number " + std::to_string(index) + " out of sequence (expected " +
               std::to_string(ele_base + i) + ")");
    }
    Tet t;
    for (std::size_t k = 0; k < 4; ++k) {
      const long long v = ele.integer("node index") - base;
      if (v < 0 || v >= n) {
        ele.fail("node index " + std::to_string(v + base) + " out of range [" +
                 std::to_string(base) + ", " + std::to_string(base + n - 1) + "]");
      }
      t[k] = static_cast<int>(v);
    }
    for (long long a = 0; a < ele_attributes; ++a)
      (void)ele.real("attribute");
    ele.end_of_line("the tetrahedron");
    mesh.tets.push_back(t);
    detail::check_tet_at(mesh, mesh.tets.size() - 1, ele.name(), ele.line());
  }
  if (ele.next()) {
    ele.fail("more lines than the " + std::to_string(m) + " tetrahedra the header declares");
  }
  if (mesh.tets.empty()) ele.fail("the file declares no tetrahedra");
  return mesh;
}

TetMesh load_tetgen(const std::string& base_path, const MeshLoadOptions& options) {
  const std::string node = base_path + ".node";
  const std::string ele = base_path + ".ele";
  const std::string node_text = detail::read_text_file(node);
  const std::string ele_text = detail::read_text_file(ele);
  return parse_tetgen(node_text, node, ele_text, ele, options);
}

TetMesh load_tet_mesh(const std::string& path, const MeshLoadOptions& options) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  if (ext == ".msh") return load_gmsh(path, options);
  if (ext == ".node" || ext == ".ele") {
    return load_tetgen((p.parent_path() / p.stem()).string(), options);
  }
  throw MeshFileError(path, 0,
                      "unknown mesh file extension '" + ext + "' (expected .msh, .node or .ele)");
}

std::string to_tetgen_node(const TetMesh& mesh) {
  std::ostringstream os;
  os << std::setprecision(17);
  os << "# written by imp: <index> <x> <y> <z> [m] <marker: 1 = fixed>\n";
  os << mesh.nodes.size() << " 3 0 1\n";
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
    const auto& p = mesh.nodes[i];
    const bool fixed = i < mesh.fixed.size() && mesh.fixed[i] != 0;
    os << i << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << (fixed ? 1 : 0) << '\n';
  }
  return os.str();
}

std::string to_tetgen_ele(const TetMesh& mesh) {
  std::ostringstream os;
  os << "# written by imp: <index> <four node indices, 0-based, positive volume>\n";
  os << mesh.tets.size() << " 4 0\n";
  for (std::size_t i = 0; i < mesh.tets.size(); ++i) {
    const Tet& t = mesh.tets[i];
    os << i << ' ' << t[0] << ' ' << t[1] << ' ' << t[2] << ' ' << t[3] << '\n';
  }
  return os.str();
}

void save_tetgen(const TetMesh& mesh, const std::string& base_path) {
  write_file(base_path + ".node", to_tetgen_node(mesh));
  write_file(base_path + ".ele", to_tetgen_ele(mesh));
}

void save_gmsh(const TetMesh& mesh, const std::string& path, GmshVersion version, int fixed_tag) {
  write_file(path, to_gmsh(mesh, version, fixed_tag));
}

}  // namespace imp::host
