#include "host/surface/mesh_io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace imp::host {

// ---- MeshSource ---------------------------------------------------------------------------------

std::string MeshSource::name() const {
  return file.empty() ? std::string("mesh") : file;
}

std::string MeshSource::where_vertex(int vertex) const {
  const std::string id = "vertex " + std::to_string(vertex);
  if (file.empty()) return id;
  const auto v = static_cast<std::size_t>(vertex);
  if (vertex >= 0 && v < vertex_line.size() && vertex_line[v] > 0) {
    return file + ":" + std::to_string(vertex_line[v]) + " (" + id + ")";
  }
  return file + " (" + id + ")";
}

std::string MeshSource::where_triangle(int triangle) const {
  if (file.empty()) return "triangle " + std::to_string(triangle);
  const auto t = static_cast<std::size_t>(triangle);
  const int face = (triangle >= 0 && t < face_index.size()) ? face_index[t] : triangle;
  const std::string id = "face " + std::to_string(face);
  if (triangle >= 0 && t < face_line.size() && face_line[t] > 0) {
    return file + ":" + std::to_string(face_line[t]) + " (" + id + ")";
  }
  return file + " (" + id + ")";
}

namespace {

[[noreturn]] void fail_at(const std::string& name, int line, const std::string& what) {
  throw SurfaceMeshError(name + ":" + std::to_string(line) + ": " + what);
}

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw SurfaceMeshError(name + ": " + what);
}

/// Splits on blanks (space, tab, CR).
std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r'))
      ++i;
    const std::size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r')
      ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

std::optional<double> parse_double(std::string_view token) {
  double value = 0.0;
  const char* end = token.data() + token.size();
  const char* begin = token.data();
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::optional<long long> parse_int(std::string_view token) {
  long long value = 0;
  const char* end = token.data() + token.size();
  const char* begin = token.data();
  if (begin != end && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::string quoted(std::string_view token) {
  return "'" + std::string(token) + "'";
}

/// Reads lines and counts them; `content()` skips blank lines and, when `hash_comments`, lines
/// starting with '#' and the part of a line after '#'.
class LineReader {
 public:
  LineReader(std::istream& in, bool hash_comments) : in_(in), hash_comments_(hash_comments) {}

  bool next_raw(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }

  /// The next non-blank line split into tokens; false at end of file.
  bool content(std::vector<std::string_view>& tokens) {
    while (next_raw(buffer_)) {
      std::string_view view(buffer_);
      if (hash_comments_) {
        const auto hash = view.find('#');
        if (hash != std::string_view::npos) view = view.substr(0, hash);
      }
      tokens = split(view);
      if (!tokens.empty()) return true;
    }
    return false;
  }

  [[nodiscard]] int line() const { return line_; }

 private:
  std::istream& in_;
  bool hash_comments_;
  std::string buffer_;
  int line_ = 0;
};

void add_vertex(SurfaceMeshFile& out, const std::string& name, int line,
                std::span<const std::string_view> coords) {
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    const auto value = parse_double(coords[static_cast<std::size_t>(k)]);
    if (!value) {
      fail_at(
          name, line,
          "vertex coordinate " + quoted(coords[static_cast<std::size_t>(k)]) + " is not a number");
    }
    if (!std::isfinite(*value)) {
      fail_at(
          name, line,
          "vertex coordinate " + quoted(coords[static_cast<std::size_t>(k)]) + " is not finite");
    }
    p[k] = *value;
  }
  out.mesh.vertices.push_back(p);
  out.source.vertex_line.push_back(line);
}

/// Appends the fan triangulation of one polygon (indices already resolved and range-checked).
void add_polygon(SurfaceMeshFile& out, std::span<const int> corners, int line, int face) {
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
    out.mesh.triangles.push_back({corners[0], corners[i], corners[i + 1]});
    out.source.face_line.push_back(line);
    out.source.face_index.push_back(face);
  }
}

std::string lower_extension(const std::string& path) {
  const auto slash = path.find_last_of("/\\");
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// ---- PLY
// ------------------------------------------------------------------------------------------

enum class PlyType : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

std::optional<PlyType> ply_type(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, PlyType>, 16> kNames{{
      {"char", PlyType::kInt8},
      {"int8", PlyType::kInt8},
      {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},
      {"short", PlyType::kInt16},
      {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},
      {"uint16", PlyType::kUint16},
      {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},
      {"uint", PlyType::kUint32},
      {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},
      {"float32", PlyType::kFloat32},
      {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64},
  }};
  for (const auto& [n, t] : kNames) {
    if (n == name) return t;
  }
  return std::nullopt;
}

std::size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool ply_is_integer(PlyType t) {
  return t != PlyType::kFloat32 && t != PlyType::kFloat64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  int header_line = 0;
  std::vector<PlyProperty> properties;
};

/// Decodes one little-endian binary value.
double ply_decode(const unsigned char* b, PlyType t) {
  static_assert(std::endian::native == std::endian::little,
                "the binary PLY reader assumes a little-endian host");
  switch (t) {
    case PlyType::kInt8: {
      std::int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case PlyType::kUint8:
      return b[0];
    case PlyType::kInt16: {
      std::int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case PlyType::kInt32: {
      std::int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0.0;
}

/// Supplies property values of one record either from a text line or from the binary stream.
class PlyValueSource {
 public:
  PlyValueSource(std::istream& in, const std::string& name, bool binary)
      : in_(in), name_(name), binary_(binary), lines_(in, false) {}

  /// Starts a record (reads the next text line in ASCII mode). `what` names it for messages.
  void begin_record(const std::string& what) {
    what_ = what;
    if (binary_) return;
    if (!lines_.content(tokens_)) {
      fail(name_, "unexpected end of file in the data: " + what + " is missing");
    }
    next_token_ = 0;
    line_ = header_lines_ + lines_.line();
  }

  void end_record() {
    if (!binary_ && next_token_ != tokens_.size()) {
      fail_at(name_, line_,
              what_ + " has " + std::to_string(tokens_.size()) +
                  " values, more than its element declares (" + std::to_string(next_token_) + ")");
    }
  }

  double value(PlyType t) {
    if (binary_) {
      std::array<unsigned char, 8> bytes{};
      const auto n = ply_size(t);
      if (!in_.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(n))) {
        fail(name_, "unexpected end of file in the binary data: " + what_ + " is truncated");
      }
      return ply_decode(bytes.data(), t);
    }
    if (next_token_ >= tokens_.size()) {
      fail_at(name_, line_, what_ + " has too few values");
    }
    const auto token = tokens_[next_token_++];
    const auto parsed = parse_double(token);
    if (!parsed) fail_at(name_, line_, what_ + ": value " + quoted(token) + " is not a number");
    if (ply_is_integer(t) && *parsed != std::floor(*parsed)) {
      fail_at(name_, line_, what_ + ": value " + quoted(token) + " should be an integer");
    }
    return *parsed;
  }

  /// 0 in binary mode (no lines).
  [[nodiscard]] int line() const { return binary_ ? 0 : line_; }
  void set_header_lines(int n) { header_lines_ = n; }

 private:
  std::istream& in_;
  const std::string& name_;
  bool binary_;
  LineReader lines_;
  std::vector<std::string_view> tokens_;
  std::size_t next_token_ = 0;
  std::string what_;
  int header_lines_ = 0;
  int line_ = 0;
};

}  // namespace

// ---- OFF ----------------------------------------------------------------------------------------

SurfaceMeshFile read_off(std::istream& in, const std::string& name) {
  SurfaceMeshFile out;
  out.source.file = name;
  LineReader lines(in, true);
  std::vector<std::string_view> tokens;
  if (!lines.content(tokens)) fail(name, "empty file: expected an 'OFF' header");
  static constexpr std::array<std::string_view, 5> kHeaders{"OFF", "COFF", "NOFF", "CNOFF",
                                                            "STOFF"};
  const auto header = tokens[0];
  if (std::find(kHeaders.begin(), kHeaders.end(), header) == kHeaders.end()) {
    fail_at(name, lines.line(),
            "expected the header 'OFF' (or COFF/NOFF/CNOFF/STOFF), found " + quoted(header));
  }
  std::vector<std::string_view> counts(tokens.begin() + 1, tokens.end());
  if (counts.empty()) {
    if (!lines.content(tokens)) fail(name, "unexpected end of file: expected the element counts");
    counts = tokens;
  }
  const int counts_at = lines.line();
  if (counts.size() < 2) {
    fail_at(name, counts_at, "expected 'vertex_count face_count [edge_count]'");
  }
  const auto nv = parse_int(counts[0]);
  const auto nf = parse_int(counts[1]);
  if (!nv || *nv < 0 || *nv > std::numeric_limits<int>::max()) {
    fail_at(name, counts_at,
            "vertex count " + quoted(counts[0]) + " is not a non-negative integer");
  }
  if (!nf || *nf < 0 || *nf > std::numeric_limits<int>::max()) {
    fail_at(name, counts_at, "face count " + quoted(counts[1]) + " is not a non-negative integer");
  }
  const int vertex_count = static_cast<int>(*nv);
  const int face_count = static_cast<int>(*nf);
  out.mesh.vertices.reserve(static_cast<std::size_t>(vertex_count));
  for (int v = 0; v < vertex_count; ++v) {
    if (!lines.content(tokens)) {
      fail(name, "unexpected end of file: the header declares " + std::to_string(vertex_count) +
                     " vertices, found " + std::to_string(v));
    }
    if (tokens.size() < 3) fail_at(name, lines.line(), "a vertex needs three coordinates");
    add_vertex(out, name, lines.line(), tokens);
  }
  std::vector<int> corners;
  for (int f = 0; f < face_count; ++f) {
    if (!lines.content(tokens)) {
      fail(name, "unexpected end of file: the header declares " + std::to_string(face_count) +
                     " faces, found " + std::to_string(f));
    }
    const auto k = parse_int(tokens[0]);
    if (!k)
      fail_at(name, lines.line(), "face corner count " + quoted(tokens[0]) + " is not an integer");
    if (*k < 3) {
      fail_at(name, lines.line(),
              "a face needs at least 3 corners, this one has " + std::to_string(*k));
    }
    if (static_cast<long long>(tokens.size()) < *k + 1) {
      fail_at(name, lines.line(),
              "the face declares " + std::to_string(*k) + " corners but lists " +
                  std::to_string(tokens.size() - 1));
    }
    corners.clear();
    for (long long c = 1; c <= *k; ++c) {
      const auto token = tokens[static_cast<std::size_t>(c)];
      const auto index = parse_int(token);
      if (!index)
        fail_at(name, lines.line(), "vertex index " + quoted(token) + " is not an integer");
      if (*index < 0 || *index >= vertex_count) {
        fail_at(name, lines.line(),
                "vertex index " + std::to_string(*index) + " is out of range [0, " +
                    std::to_string(vertex_count) + ")");
      }
      corners.push_back(static_cast<int>(*index));
    }
    add_polygon(out, corners, lines.line(), f);
  }
  return out;
}

// ---- PLY ----------------------------------------------------------------------------------------

SurfaceMeshFile read_ply(std::istream& in, const std::string& name) {
  SurfaceMeshFile out;
  out.source.file = name;
  LineReader header(in, false);
  std::string line;
  if (!header.next_raw(line) || line != "ply") {
    fail_at(name, 1, "expected the magic line 'ply'");
  }
  bool binary = false;
  bool have_format = false;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (header.next_raw(line)) {
    const auto t = split(line);
    if (t.empty()) continue;
    const int at = header.line();
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() < 3) fail_at(name, at, "expected 'format <type> 1.0'");
      if (t[1] == "ascii") {
        binary = false;
      } else if (t[1] == "binary_little_endian") {
        binary = true;
      } else if (t[1] == "binary_big_endian") {
        fail_at(name, at, "binary_big_endian PLY is not supported (convert to little-endian)");
      } else {
        fail_at(name, at, "unknown PLY format " + quoted(t[1]));
      }
      have_format = true;
    } else if (t[0] == "element") {
      if (t.size() != 3) fail_at(name, at, "expected 'element <name> <count>'");
      const auto count = parse_int(t[2]);
      if (!count || *count < 0 || *count > std::numeric_limits<int>::max()) {
        fail_at(name, at, "element count " + quoted(t[2]) + " is not a non-negative integer");
      }
      elements.push_back(PlyElement{std::string(t[1]), *count, at, {}});
    } else if (t[0] == "property") {
      if (elements.empty()) fail_at(name, at, "a property before any element");
      PlyProperty p;
      if (t.size() == 5 && t[1] == "list") {
        const auto ct = ply_type(t[2]);
        const auto it = ply_type(t[3]);
        if (!ct || !ply_is_integer(*ct)) {
          fail_at(name, at, "list count type " + quoted(t[2]) + " is not an integer type");
        }
        if (!it) fail_at(name, at, "unknown property type " + quoted(t[3]));
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
        p.name = std::string(t[4]);
      } else if (t.size() == 3) {
        const auto st = ply_type(t[1]);
        if (!st) fail_at(name, at, "unknown property type " + quoted(t[1]));
        p.type = *st;
        p.name = std::string(t[2]);
      } else {
        fail_at(name, at, "expected 'property <type> <name>' or 'property list <t> <t> <name>'");
      }
      elements.back().properties.push_back(p);
    } else if (t[0] == "end_header") {
      ended = true;
      break;
    } else {
      fail_at(name, at, "unknown header keyword " + quoted(t[0]));
    }
  }
  if (!ended) fail(name, "the header has no 'end_header'");
  if (!have_format) fail(name, "the header has no 'format' line");

  const PlyElement* vertex_el = nullptr;
  const PlyElement* face_el = nullptr;
  for (const auto& e : elements) {
    if (e.name == "vertex") vertex_el = &e;
    if (e.name == "face") face_el = &e;
  }
  if (vertex_el == nullptr) fail(name, "the header declares no 'vertex' element");
  std::array<int, 3> xyz{-1, -1, -1};
  for (std::size_t i = 0; i < vertex_el->properties.size(); ++i) {
    const auto& p = vertex_el->properties[i];
    for (int k = 0; k < 3; ++k) {
      if (p.name == std::string(1, static_cast<char>('x' + k))) {
        if (p.is_list)
          fail_at(name, vertex_el->header_line, "vertex property " + p.name + " is a list");
        xyz[static_cast<std::size_t>(k)] = static_cast<int>(i);
      }
    }
  }
  if (std::find(xyz.begin(), xyz.end(), -1) != xyz.end()) {
    fail_at(name, vertex_el->header_line, "the vertex element needs properties x, y and z");
  }
  int face_list = -1;
  if (face_el != nullptr) {
    for (std::size_t i = 0; i < face_el->properties.size(); ++i) {
      const auto& p = face_el->properties[i];
      if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!ply_is_integer(p.type)) {
          fail_at(name, face_el->header_line, "face vertex indices must have an integer type");
        }
        face_list = static_cast<int>(i);
      }
    }
    if (face_list < 0) {
      fail_at(name, face_el->header_line,
              "the face element needs a list property 'vertex_indices' (or 'vertex_index')");
    }
  }

  const int vertex_count = static_cast<int>(vertex_el->count);
  PlyValueSource values(in, name, binary);
  values.set_header_lines(header.line());
  std::vector<int> corners;
  std::vector<double> record;
  // Faces may precede vertices in principle; resolve index ranges against the declared count.
  int face_number = 0;
  for (const auto& e : elements) {
    const bool is_vertex = &e == vertex_el;
    const bool is_face = &e == face_el;
    for (long long r = 0; r < e.count; ++r) {
      const std::string what = e.name + " " + std::to_string(r);
      values.begin_record(what);
      record.assign(e.properties.size(), 0.0);
      corners.clear();
      for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
        const auto& p = e.properties[pi];
        if (!p.is_list) {
          record[pi] = values.value(p.type);
          continue;
        }
        const double n = values.value(p.count_type);
        if (n < 0 || n > 1e6)
          fail_at(name, values.line(),
                  what + ": list length " + std::to_string(n) + " is not plausible");
        const auto count = static_cast<std::size_t>(n);
        for (std::size_t c = 0; c < count; ++c) {
          const double v = values.value(p.type);
          if (is_face && static_cast<int>(pi) == face_list) {
            if (v < 0 || v >= vertex_count) {
              const std::string location = values.line() > 0
                                               ? name + ":" + std::to_string(values.line())
                                               : name + " (face " + std::to_string(r) + ")";
              throw SurfaceMeshError(location + ": vertex index " +
                                     std::to_string(static_cast<long long>(v)) +
                                     " is out of range [0, " + std::to_string(vertex_count) + ")");
            }
            corners.push_back(static_cast<int>(v));
          }
        }
      }
      values.end_record();
      if (is_vertex) {
        Eigen::Vector3d p;
        for (int k = 0; k < 3; ++k)
          p[k] = record[static_cast<std::size_t>(xyz[static_cast<std::size_t>(k)])];
        if (!p.allFinite()) {
          const std::string location = values.line() > 0
                                           ? name + ":" + std::to_string(values.line())
                                           : name + " (vertex " + std::to_string(r) + ")";
          throw SurfaceMeshError(location + ": vertex coordinates are not finite");
        }
        out.mesh.vertices.push_back(p);
        out.source.vertex_line.push_back(values.line());
      } else if (is_face) {
        if (corners.size() < 3) {
          const std::string location = values.line() > 0
                                           ? name + ":" + std::to_string(values.line())
                                           : name + " (face " + std::to_string(r) + ")";
          throw SurfaceMeshError(location + ": a face needs at least 3 corners, this one has " +
                                 std::to_string(corners.size()));
        }
        add_polygon(out, corners, values.line(), face_number);
        ++face_number;
      }
    }
  }
  return out;
}

// ---- OBJ ----------------------------------------------------------------------------------------

SurfaceMeshFile read_obj(std::istream& in, const std::string& name) {
  SurfaceMeshFile out;
  out.source.file = name;
  LineReader lines(in, true);
  std::vector<std::string_view> tokens;
  // Faces are kept with their raw (possibly forward-referencing) indices until all vertices are
  // known; negative indices are relative to the vertices read so far.
  struct PendingFace {
    std::vector<long long> corners;
    int line;
  };
  std::vector<PendingFace> faces;
  while (lines.content(tokens)) {
    const auto key = tokens[0];
    if (key == "v") {
      if (tokens.size() < 4) fail_at(name, lines.line(), "a vertex 'v' needs three coordinates");
      add_vertex(out, name, lines.line(), std::span(tokens).subspan(1));
    } else if (key == "f") {
      if (tokens.size() < 4) {
        fail_at(
            name, lines.line(),
            "a face needs at least 3 corners, this one has " + std::to_string(tokens.size() - 1));
      }
      PendingFace face{{}, lines.line()};
      for (std::size_t c = 1; c < tokens.size(); ++c) {
        const auto token = tokens[c];
        const auto index_text = token.substr(0, token.find('/'));
        const auto index = parse_int(index_text);
        if (!index || *index == 0) {
          fail_at(name, lines.line(),
                  "face corner " + quoted(token) + " has no valid vertex index");
        }
        long long resolved =
            *index > 0 ? *index - 1 : static_cast<long long>(out.mesh.vertices.size()) + *index;
        if (resolved < 0) {
          fail_at(name, lines.line(),
                  "relative vertex index " + std::to_string(*index) +
                      " points before the first vertex");
        }
        face.corners.push_back(resolved);
      }
      faces.push_back(std::move(face));
    }
    // vt, vn, vp, g, o, s, l, usemtl, mtllib, ...: not geometry of the surface, ignored.
  }
  const auto vertex_count = static_cast<long long>(out.mesh.vertices.size());
  std::vector<int> corners;
  int face_number = 0;
  for (const auto& f : faces) {
    corners.clear();
    for (const long long c : f.corners) {
      if (c >= vertex_count) {
        fail_at(name, f.line,
                "vertex index " + std::to_string(c + 1) + " is out of range [1, " +
                    std::to_string(vertex_count) + "]");
      }
      corners.push_back(static_cast<int>(c));
    }
    add_polygon(out, corners, f.line, face_number++);
  }
  return out;
}

// ---- by extension -------------------------------------------------------------------------------

SurfaceMeshFile read_surface_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != "off" && ext != "ply" && ext != "obj") {
    throw SurfaceMeshError(path + ": unknown mesh format '." + ext +
                           "' (expected .off, .ply or .obj)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SurfaceMeshError(path + ": cannot open the file for reading");
  if (ext == "off") return read_off(in, path);
  if (ext == "ply") return read_ply(in, path);
  return read_obj(in, path);
}

void write_off(const TriangleMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw SurfaceMeshError(path + ": cannot open the file for writing");
  out.precision(17);
  out << "OFF\n" << mesh.vertices.size() << ' ' << mesh.triangles.size() << " 0\n";
  for (const auto& v : mesh.vertices)
    out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : mesh.triangles)
    out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  if (!out) throw SurfaceMeshError(path + ": write failed");
}

}  // namespace imp::host
