// The Gmsh .msh reader (ASCII 2.x and 4.1) and writer.
#include <iomanip>
#include <map>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "host/mesh/line_reader.hpp"
#include "host/mesh/mesh_files.hpp"

namespace imp::host {
namespace {

using detail::kMaxMeshFileCount;

/// Nodes per element for the types a volume mesh may carry besides its tetrahedra, or −1.
int lower_dim_nodes(long long type) {
  switch (type) {
    case 15:
      return 1;  // point
    case 1:
      return 2;  // 2-node line
    case 2:
      return 3;  // 3-node triangle
    default:
      return -1;
  }
}

std::string type_name(long long type) {
  switch (type) {
    case 3:
      return "4-node quadrangle";
    case 5:
      return "8-node hexahedron";
    case 6:
      return "6-node prism";
    case 7:
      return "5-node pyramid";
    case 8:
      return "3-node second-order line";
    case 9:
      return "6-node second-order triangle";
    case 11:
      return "10-node second-order tetrahedron";
    default:
      return "element type " + std::to_string(type);
  }
}

class GmshParser {
 public:
  GmshParser(std::string_view text, std::string_view name, const MeshLoadOptions& options)
      : in_(text, std::string(name), 0, true), options_(options) {}

  TetMesh parse() {
    bool have_format = false;
    bool have_elements = false;
    while (in_.next()) {
      const std::string marker(in_.token("section"));
      if (marker == "$MeshFormat") {
        read_format();
        have_format = true;
      } else if (!have_format) {
        in_.fail("expected $MeshFormat first, found '" + marker + "'");
      } else if (marker == "$Entities" && version_ == 4) {
        read_entities();
      } else if (marker == "$Nodes") {
        version_ == 2 ? read_nodes_v2() : read_nodes_v4();
      } else if (marker == "$Elements") {
        if (!have_nodes_) in_.fail("$Elements before $Nodes");
        version_ == 2 ? read_elements_v2() : read_elements_v4();
        have_elements = true;
      } else if (marker.size() > 1 && marker[0] == '$' && marker.rfind("$End", 0) != 0) {
        skip_section(marker.substr(1));
      } else {
        in_.fail("unexpected line '" + in_.joined() + "' outside any section");
      }
    }
    if (!have_format) in_.fail("no $MeshFormat section: not a Gmsh mesh file");
    if (!have_nodes_) in_.fail("no $Nodes section");
    if (!have_elements) in_.fail("no $Elements section");
    if (mesh_.tets.empty()) in_.fail("the file holds no 4-node tetrahedra");
    // Fixed flags from the lower-dimensional elements of the fixed physical group.
    for (int node : fixed_nodes_)
      mesh_.fixed[static_cast<std::size_t>(node)] = 1;
    return std::move(mesh_);
  }

 private:
  void read_format() {
    in_.require_line("'<version> <file-type> <data-size>'");
    const std::string v(in_.token("version"));
    const long long file_type = in_.integer("file type");
    (void)in_.integer("data size");
    if (file_type != 0) in_.fail("binary .msh files are not supported (file type 1)");
    if (v == "2" || v == "2.0" || v == "2.1" || v == "2.2") {
      version_ = 2;
    } else if (v == "4.1") {
      version_ = 4;
    } else {
      in_.fail("unsupported .msh version " + v + " (supported: 2.2 and 4.1 ASCII)");
    }
    expect_end("MeshFormat");
  }

  void expect_end(const std::string& section) {
    in_.require_line("$End" + section);
    if (in_.joined() != "$End" + section) {
      in_.fail("expected $End" + section + ", found '" + in_.joined() + "'");
    }
  }

  void skip_section(const std::string& section) {
    while (in_.next()) {
      if (in_.joined() == "$End" + section) return;
    }
    in_.fail("unterminated section $" + section + " (no $End" + section + ")");
  }

  void add_node(long long tag) {
    if (!node_index_.emplace(tag, static_cast<int>(mesh_.nodes.size())).second) {
      in_.fail("node tag " + std::to_string(tag) + " appears twice");
    }
  }

  Eigen::Vector3d read_xyz() {
    Eigen::Vector3d p;
    p.x() = in_.real("x");
    p.y() = in_.real("y");
    p.z() = in_.real("z");
    return p;
  }

  int node_of(long long tag) {
    const auto it = node_index_.find(tag);
    if (it == node_index_.end()) {
      in_.fail("node tag " + std::to_string(tag) + " is not defined in $Nodes");
    }
    return it->second;
  }

  void finish_nodes() {
    mesh_.fixed.assign(mesh_.nodes.size(), 0);
    have_nodes_ = true;
  }

  void read_nodes_v2() {
    in_.require_line("the number of nodes");
    const long long n = in_.count("number of nodes", kMaxMeshFileCount);
    in_.end_of_line("the number of nodes");
    for (long long i = 0; i < n; ++i) {
      if (!in_.next() || in_.joined() == "$EndNodes") {
        in_.fail("found " + std::to_string(i) + " of the " + std::to_string(n) + " nodes declared");
      }
      add_node(in_.integer("node tag"));
      mesh_.nodes.push_back(read_xyz());
      in_.end_of_line("the node");
    }
    expect_end("Nodes");
    finish_nodes();
  }

  void read_nodes_v4() {
    in_.require_line("'<numEntityBlocks> <numNodes> <minNodeTag> <maxNodeTag>'");
    const long long blocks = in_.count("number of entity blocks", kMaxMeshFileCount);
    const long long n = in_.count("number of nodes", kMaxMeshFileCount);
    long long seen = 0;
    for (long long b = 0; b < blocks; ++b) {
      in_.require_line("a node block header '<entityDim> <entityTag> <parametric> <numNodes>'");
      const long long dim = in_.integer("entity dimension");
      (void)in_.integer("entity tag");
      const long long parametric = in_.integer("parametric flag");
      const long long count = in_.count("number of nodes in block", kMaxMeshFileCount);
      in_.end_of_line("the node block header");
      if (seen + count > n) {
        in_.fail("node blocks hold more than the " + std::to_string(n) + " nodes declared");
      }
      for (long long i = 0; i < count; ++i) {
        in_.require_line("a node tag");
        add_node(in_.integer("node tag"));
        mesh_.nodes.emplace_back(Eigen::Vector3d::Zero());
        in_.end_of_line("the node tag");
      }
      for (long long i = 0; i < count; ++i) {
        in_.require_line("node coordinates");
        mesh_.nodes[static_cast<std::size_t>(seen + i)] = read_xyz();
        if (parametric != 0) {
          for (long long d = 0; d < dim; ++d)
            (void)in_.real("parametric coordinate");
        }
        in_.end_of_line("the node coordinates");
      }
      seen += count;
    }
    if (seen != n) {
      in_.fail("node blocks hold " + std::to_string(seen) + " nodes, the header declares " +
               std::to_string(n));
    }
    expect_end("Nodes");
    finish_nodes();
  }

  /// Reads `count` node tags of an element of type `type`; adds a tetrahedron or, for a
  /// lower-dimensional element in the fixed group, marks its nodes.
  void read_element_nodes(long long type, bool in_fixed_group) {
    if (type == 4) {
      Tet t;
      for (std::size_t k = 0; k < 4; ++k)
        t[k] = node_of(in_.integer("node tag"));
      in_.end_of_line("the tetrahedron");
      mesh_.tets.push_back(t);
      detail::check_tet_at(mesh_, mesh_.tets.size() - 1, in_.name(), in_.line());
      return;
    }
    const int nodes = lower_dim_nodes(type);
    if (nodes < 0) {
      in_.fail("unsupported element: " + type_name(type) +
               " (only 4-node tetrahedra, plus points, lines and triangles, are read)");
    }
    for (int k = 0; k < nodes; ++k) {
      const int v = node_of(in_.integer("node tag"));
      if (in_fixed_group) fixed_nodes_.push_back(v);
    }
    in_.end_of_line("the element");
  }

  void read_elements_v2() {
    in_.require_line("the number of elements");
    const long long m = in_.count("number of elements", kMaxMeshFileCount);
    in_.end_of_line("the number of elements");
    for (long long i = 0; i < m; ++i) {
      if (!in_.next() || in_.joined() == "$EndElements") {
        in_.fail("found " + std::to_string(i) + " of the " + std::to_string(m) +
                 " elements declared");
      }
      (void)in_.integer("element tag");
      const long long type = in_.integer("element type");
      const long long tags = in_.count("number of tags", 100);
      long long physical = -1;
      for (long long k = 0; k < tags; ++k) {
        const long long t = in_.integer("tag");
        if (k == 0) physical = t;
      }
      read_element_nodes(
          type, options_.fixed_physical_tag >= 0 && physical == options_.fixed_physical_tag);
    }
    expect_end("Elements");
  }

  void read_entities() {
    in_.require_line("'<numPoints> <numCurves> <numSurfaces> <numVolumes>'");
    std::array<long long, 4> counts{};
    for (auto& c : counts)
      c = in_.count("number of entities", kMaxMeshFileCount);
    in_.end_of_line("the entity counts");
    for (int dim = 0; dim < 4; ++dim) {
      for (long long e = 0; e < counts[static_cast<std::size_t>(dim)]; ++e) {
        in_.require_line("an entity");
        const long long tag = in_.integer("entity tag");
        const int reals = dim == 0 ? 3 : 6;
        for (int r = 0; r < reals; ++r)
          (void)in_.real("bounding box");
        const long long nphys = in_.count("number of physical tags", 1000);
        auto& phys = physical_[{dim, tag}];
        for (long long k = 0; k < nphys; ++k)
          phys.push_back(in_.integer("physical tag"));
        if (dim > 0) {
          const long long nb = in_.count("number of bounding entities", kMaxMeshFileCount);
          for (long long k = 0; k < nb; ++k)
            (void)in_.integer("bounding entity");
        }
        in_.end_of_line("the entity");
      }
    }
    expect_end("Entities");
  }

  void read_elements_v4() {
    in_.require_line("'<numEntityBlocks> <numElements> <minTag> <maxTag>'");
    const long long blocks = in_.count("number of entity blocks", kMaxMeshFileCount);
    const long long m = in_.count("number of elements", kMaxMeshFileCount);
    long long seen = 0;
    for (long long b = 0; b < blocks; ++b) {
      in_.require_line("an element block header '<entityDim> <entityTag> <type> <count>'");
      const long long dim = in_.integer("entity dimension");
      const long long tag = in_.integer("entity tag");
      const long long type = in_.integer("element type");
      const long long count = in_.count("number of elements in block", kMaxMeshFileCount);
      in_.end_of_line("the element block header");
      if (type != 4 && lower_dim_nodes(type) < 0) {
        in_.fail("unsupported element: " + type_name(type) +
                 " (only 4-node tetrahedra, plus points, lines and triangles, are read)");
      }
      bool fixed_group = false;
      if (options_.fixed_physical_tag >= 0) {
        const auto it = physical_.find({static_cast<int>(dim), tag});
        if (it != physical_.end()) {
          for (long long p : it->second)
            fixed_group |= (p == options_.fixed_physical_tag);
        }
      }
      if (seen + count > m) {
        in_.fail("element blocks hold more than the " + std::to_string(m) + " elements declared");
      }
      for (long long i = 0; i < count; ++i) {
        in_.require_line("an element");
        (void)in_.integer("element tag");
        read_element_nodes(type, fixed_group);
      }
      seen += count;
    }
    if (seen != m) {
      in_.fail("element blocks hold " + std::to_string(seen) + " elements, the header declares " +
               std::to_string(m));
    }
    expect_end("Elements");
  }

  detail::LineReader in_;
  MeshLoadOptions options_;
  int version_ = 0;
  bool have_nodes_ = false;
  TetMesh mesh_;
  std::unordered_map<long long, int> node_index_;
  std::map<std::pair<int, long long>, std::vector<long long>> physical_;
  std::vector<int> fixed_nodes_;
};

}  // namespace

TetMesh parse_gmsh(std::string_view text, std::string_view name, const MeshLoadOptions& options) {
  return GmshParser(text, name, options).parse();
}

TetMesh load_gmsh(const std::string& path, const MeshLoadOptions& options) {
  return parse_gmsh(detail::read_text_file(path), path, options);
}

std::string to_gmsh(const TetMesh& mesh, GmshVersion version, int fixed_tag) {
  std::vector<std::size_t> fixed;
  for (std::size_t i = 0; i < mesh.fixed.size(); ++i) {
    if (mesh.fixed[i] != 0) fixed.push_back(i);
  }
  std::ostringstream os;
  os << std::setprecision(17);
  const std::size_t n = mesh.nodes.size();
  const std::size_t m = mesh.tets.size();
  if (version == GmshVersion::kV2) {
    os << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
    os << "$Nodes\n" << n << '\n';
    for (std::size_t i = 0; i < n; ++i) {
      const auto& p = mesh.nodes[i];
      os << i + 1 << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
    os << "$EndNodes\n$Elements\n" << fixed.size() + m << '\n';
    std::size_t e = 1;
    for (std::size_t f : fixed)
      os << e++ << " 15 2 " << fixed_tag << " 1 " << f + 1 << '\n';
    for (const Tet& t : mesh.tets) {
      os << e++ << " 4 2 1 1 " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << ' ' << t[3] + 1
         << '\n';
    }
    os << "$EndElements\n";
    return os.str();
  }
  // 4.1: one point entity per fixed node (physical group fixed_tag), one volume (group 1).
  os << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  os << "$Entities\n" << fixed.size() << " 0 0 1\n";
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    const auto& p = mesh.nodes[fixed[k]];
    os << k + 1 << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << " 1 " << fixed_tag << '\n';
  }
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  if (n > 0) {
    lo = hi = mesh.nodes[0];
    for (const auto& p : mesh.nodes) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  os << "1 " << lo.x() << ' ' << lo.y() << ' ' << lo.z() << ' ' << hi.x() << ' ' << hi.y() << ' '
     << hi.z() << " 1 1 0\n$EndEntities\n";
  os << "$Nodes\n1 " << n << " 1 " << n << "\n3 1 0 " << n << '\n';
  for (std::size_t i = 0; i < n; ++i)
    os << i + 1 << '\n';
  for (const auto& p : mesh.nodes)
    os << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  os << "$EndNodes\n";
  os << "$Elements\n"
     << fixed.size() + 1 << ' ' << fixed.size() + m << " 1 " << fixed.size() + m << '\n';
  std::size_t e = 1;
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    os << "0 " << k + 1 << " 15 1\n" << e++ << ' ' << fixed[k] + 1 << '\n';
  }
  os << "3 1 4 " << m << '\n';
  for (const Tet& t : mesh.tets) {
    os << e++ << ' ' << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << ' ' << t[3] + 1 << '\n';
  }
  os << "$EndElements\n";
  return os.str();
}

}  // namespace imp::host
