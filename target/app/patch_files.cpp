#include "target/app/patch_files.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::app {

std::string write_topology_file(const std::string& path, const geo::PatchTopology& t) {
  std::ofstream f(path);
  if (!f) return "cannot write " + path;
  f.precision(17);
  f << "imp-topology 1\nsession " << t.session_id << "\ncounts " << t.vertex_count << ' '
    << t.triangle_count << ' ' << t.seed_vertex << '\n';
  for (std::uint32_t v = 0; v < t.vertex_count; ++v)
    f << "v " << t.uv_scs[v].x() << ' ' << t.uv_scs[v].y() << '\n';
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    const auto& tri = t.triangles[k];
    f << "t " << tri[0] << ' ' << tri[1] << ' ' << tri[2] << ' ' << t.principal_tangent_scs[k].x()
      << ' ' << t.principal_tangent_scs[k].y() << '\n';
  }
  return f ? std::string{} : "write error on " + path;
}

std::string read_topology_file(const std::string& path, geo::PatchTopology& t) {
  std::ifstream f(path);
  if (!f) return path + ": cannot open";
  std::string line, word;
  std::size_t line_no = 0;
  auto err = [&](const std::string& what) {
    return path + ":" + std::to_string(line_no) + ": " + what;
  };
  auto next = [&](std::istringstream& in) {
    while (std::getline(f, line)) {
      ++line_no;
      if (line.empty() || line[0] == '#') continue;
      in = std::istringstream(line);
      return true;
    }
    return false;
  };
  std::istringstream in;
  int version = 0;
  if (!next(in) || !(in >> word >> version) || word != "imp-topology" || version != 1)
    return err("expected the header 'imp-topology 1'");
  t = geo::PatchTopology{};
  if (!next(in) || !(in >> word >> t.session_id) || word != "session")
    return err("expected 'session <id>'");
  std::uint64_t nv = 0, nt = 0, seed = 0;
  if (!next(in) || !(in >> word >> nv >> nt >> seed) || word != "counts")
    return err("expected 'counts <vertices> <triangles> <seed>'");
  if (nv == 0 || nv > geo::kMaxVertices)
    return err("vertex count " + std::to_string(nv) + " outside 1.." +
               std::to_string(geo::kMaxVertices));
  if (nt == 0 || nt > geo::kMaxTriangles)
    return err("triangle count " + std::to_string(nt) + " outside 1.." +
               std::to_string(geo::kMaxTriangles));
  t.vertex_count = static_cast<std::uint32_t>(nv);
  t.triangle_count = static_cast<std::uint32_t>(nt);
  t.seed_vertex = static_cast<std::uint32_t>(seed);
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
    double u = 0, w = 0;
    if (!next(in) || !(in >> word >> u >> w) || word != "v")
      return err("expected vertex line 'v <u> <v>' #" + std::to_string(v));
    t.uv_scs[v] = {u, w};
  }
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    std::int64_t a = 0, b = 0, c = 0;
    double tu = 0, tv = 0;
    if (!next(in) || !(in >> word >> a >> b >> c >> tu >> tv) || word != "t")
      return err("expected triangle line 't <i> <j> <k> <tu> <tv>' #" + std::to_string(k));
    for (const std::int64_t i : {a, b, c}) {
      if (i < 0 || i >= static_cast<std::int64_t>(t.vertex_count))
        return err("vertex index " + std::to_string(i) + " out of range");
    }
    t.triangles[k] = {static_cast<geo::VertexIndex>(a), static_cast<geo::VertexIndex>(b),
                      static_cast<geo::VertexIndex>(c)};
    t.principal_tangent_scs[k] = {tu, tv};
  }
  const geo::Validation v = geo::validate_topology(t);
  if (!v.ok())
    return path + ": invalid topology: " + std::string(geo::to_string(v.error)) + " at element " +
           std::to_string(v.element);
  return {};
}

namespace {
constexpr char kSeqMagic[8] = {'I', 'M', 'P', 'S', 'N', 'A', 'P', '1'};
}

std::string write_snapshot_sequence(const std::string& path,
                                    const std::vector<WireSnapshot>& snapshots) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return "cannot write " + path;
  f.write(kSeqMagic, sizeof(kSeqMagic));
  for (const WireSnapshot& s : snapshots) {
    const auto n = static_cast<std::uint32_t>(s.size());
    const unsigned char le[4] = {static_cast<unsigned char>(n), static_cast<unsigned char>(n >> 8),
                                 static_cast<unsigned char>(n >> 16),
                                 static_cast<unsigned char>(n >> 24)};
    f.write(reinterpret_cast<const char*>(le), 4);
    f.write(reinterpret_cast<const char*>(s.data()), static_cast<std::streamsize>(s.size()));
  }
  return f ? std::string{} : "write error on " + path;
}

std::string read_snapshot_sequence(const std::string& path, std::vector<WireSnapshot>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return path + ": cannot open";
  char magic[8] = {};
  if (!f.read(magic, 8) || std::memcmp(magic, kSeqMagic, 8) != 0)
    return path + ": not a snapshot sequence (magic IMPSNAP1 missing)";
  out.clear();
  auto scratch = std::make_unique<snapshot::Snapshot>();
  const std::size_t max_bytes = proto::snapshot::wire_size(geo::kMaxVertices);
  while (true) {
    unsigned char le[4];
    if (!f.read(reinterpret_cast<char*>(le), 4)) break;
    const std::uint32_t n =
        std::uint32_t{le[0]} | (std::uint32_t{le[1]} << 8) | (std::uint32_t{le[2]} << 16) |
        (std::uint32_t{le[3]} << 24);
    const std::string where = path + ": record " + std::to_string(out.size());
    if (n < sizeof(proto::snapshot::SnapshotHeader) || n > max_bytes)
      return where + ": size " + std::to_string(n) + " bytes is not a snapshot";
    WireSnapshot s(n);
    if (!f.read(reinterpret_cast<char*>(s.data()), n)) return where + ": truncated";
    const snapshot::CodecStatus st = snapshot::from_bytes(s, *scratch);
    if (st != snapshot::CodecStatus::kOk)
      return where + ": " + std::string(snapshot::to_string(st));
    out.push_back(std::move(s));
  }
  if (out.empty()) return path + ": no snapshots";
  return {};
}

std::string read_host_snapshot_file(const std::string& path, geo::PatchTopology& t,
                                    std::vector<WireSnapshot>& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return path + ": cannot open";
  char magic[8] = {};
  std::uint32_t version = 0;
  if (!f.read(magic, 8) || std::memcmp(magic, "IMPSNAPF", 8) != 0 ||
      !f.read(reinterpret_cast<char*>(&version), 4))
    return path + ": not an imp host file (magic IMPSNAPF missing)";
  if (version != 1) return path + ": host file version " + std::to_string(version) + ", expected 1";
  out.clear();
  bool have_topology = false;
  auto scratch = std::make_unique<snapshot::Snapshot>();
  const std::size_t max_bytes = proto::snapshot::wire_size(geo::kMaxVertices);
  for (std::size_t record = 0;; ++record) {
    std::uint32_t head[2] = {};
    if (!f.read(reinterpret_cast<char*>(head), 8)) break;
    const std::string where = path + ": record " + std::to_string(record);
    const std::uint32_t kind = head[0], size = head[1];
    if (size > 16u * 1024u * 1024u) return where + ": implausible size " + std::to_string(size);
    std::vector<std::byte> payload(size);
    if (!f.read(reinterpret_cast<char*>(payload.data()), size)) return where + ": truncated";
    if (kind == 1) {
      if (have_topology) return where + ": a second topology (one session per file)";
      if (size < 20) return where + ": topology record too short";
      t = geo::PatchTopology{};
      std::uint32_t counts[3];
      std::memcpy(&t.session_id, payload.data(), 8);
      std::memcpy(counts, payload.data() + 8, 12);
      if (counts[0] == 0 || counts[0] > geo::kMaxVertices || counts[1] == 0 ||
          counts[1] > geo::kMaxTriangles)
        return where + ": vertex/triangle count out of range";
      const std::size_t need = 20 + std::size_t{counts[1]} * 6 + std::size_t{counts[0]} * 16 +
                               std::size_t{counts[1]} * 16;
      if (size != need)
        return where + ": topology size " + std::to_string(size) + " != " + std::to_string(need);
      t.vertex_count = counts[0];
      t.triangle_count = counts[1];
      t.seed_vertex = counts[2];
      const std::byte* p = payload.data() + 20;
      for (std::uint32_t k = 0; k < t.triangle_count; ++k, p += 6)
        std::memcpy(t.triangles[k].data(), p, 6);
      for (std::uint32_t v = 0; v < t.vertex_count; ++v, p += 16) {
        double uv[2];
        std::memcpy(uv, p, 16);
        t.uv_scs[v] = {uv[0], uv[1]};
      }
      for (std::uint32_t k = 0; k < t.triangle_count; ++k, p += 16) {
        double tg[2];
        std::memcpy(tg, p, 16);
        t.principal_tangent_scs[k] = {tg[0], tg[1]};
      }
      const geo::Validation v = geo::validate_topology(t);
      if (!v.ok())
        return where + ": invalid topology: " + std::string(geo::to_string(v.error)) +
               " at element " + std::to_string(v.element);
      have_topology = true;
    } else if (kind == 2) {
      if (size < sizeof(proto::snapshot::SnapshotHeader) || size > max_bytes)
        return where + ": size " + std::to_string(size) + " bytes is not a snapshot";
      const snapshot::CodecStatus st = snapshot::from_bytes(payload, *scratch);
      if (st != snapshot::CodecStatus::kOk)
        return where + ": " + std::string(snapshot::to_string(st));
      out.push_back(std::move(payload));
    } else {
      return where + ": unknown record kind " + std::to_string(kind);
    }
  }
  if (!have_topology) return path + ": no topology record";
  if (out.empty()) return path + ": no snapshots";
  return {};
}

std::string make_demo_topology(const SphereCapDemo& d, geo::PatchTopology& t) {
  t = geo::PatchTopology{};
  t.session_id = d.session_id;
  const double h = d.edge_m, s3 = std::sqrt(3.0) / 2.0;
  const int n = static_cast<int>(std::ceil(2.0 * d.cap_radius_m / h)) + 2;
  auto lattice = [&](int i, int j) { return geo::Vec2((i + 0.5 * j) * h, j * s3 * h); };
  auto inside = [&](int i, int j) { return lattice(i, j).norm() <= d.cap_radius_m + 1e-12; };
  std::map<std::pair<int, int>, int> index;
  std::vector<std::array<std::pair<int, int>, 3>> tris;
  for (int j = -n; j <= n; ++j) {
    for (int i = -n; i <= n; ++i) {
      const std::array<std::array<std::pair<int, int>, 3>, 2> cells{{
          {{{i, j}, {i + 1, j}, {i, j + 1}}},
          {{{i + 1, j}, {i + 1, j + 1}, {i, j + 1}}},
      }};
      for (const auto& c : cells) {
        if (inside(c[0].first, c[0].second) && inside(c[1].first, c[1].second) &&
            inside(c[2].first, c[2].second))
          tris.push_back(c);
      }
    }
  }
  if (tris.size() > geo::kMaxTriangles) return "demo: too many triangles; raise edge_m";
  for (const auto& c : tris) {
    for (const auto& v : c)
      index.emplace(v, 0);
  }
  if (index.size() > geo::kMaxVertices) return "demo: too many vertices; raise edge_m";
  int next = 0;
  for (auto& [key, value] : index) {
    value = next;
    t.uv_scs[static_cast<std::size_t>(next)] = lattice(key.first, key.second);
    if (key.first == 0 && key.second == 0) t.seed_vertex = static_cast<std::uint32_t>(next);
    ++next;
  }
  t.vertex_count = static_cast<std::uint32_t>(index.size());
  t.triangle_count = static_cast<std::uint32_t>(tris.size());
  for (std::size_t k = 0; k < tris.size(); ++k) {
    for (std::size_t c = 0; c < 3; ++c)
      t.triangles[k][c] = static_cast<geo::VertexIndex>(index.at(tris[k][c]));
    t.principal_tangent_scs[k] = geo::Vec2(1.0, 0.0);
  }
  const geo::Validation v = geo::validate_topology(t);
  if (!v.ok())
    return "demo topology invalid: " + std::string(geo::to_string(v.error)) + " at " +
           std::to_string(v.element);
  return {};
}

void make_demo_state(const SphereCapDemo& d, const geo::PatchTopology& t, double t_s,
                     geo::PatchState& out) {
  const double R = d.radius_m + d.amplitude_m * std::sin(2.0 * M_PI * d.frequency_hz * t_s);
  out.vertex_count = t.vertex_count;
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
    const geo::Vec2 uv = t.uv_scs[v];
    // A uniformly inflating sphere: material points keep θ, φ; geodesic lengths scale with R.
    const double theta = uv.norm() / d.radius_m, phi = std::atan2(uv.y(), uv.x());
    const geo::Vec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                      std::cos(theta));
    out.position[v] = d.center_m + R * n;
    out.normal[v] = n;
    out.uv_dcs[v] = uv * (R / d.radius_m);
  }
}

std::string write_demo_files(const SphereCapDemo& d, const std::string& dir, double rate_hz) {
  auto topology = std::make_unique<geo::PatchTopology>();
  if (std::string e = make_demo_topology(d, *topology); !e.empty()) return e;
  if (std::string e = write_topology_file(dir + "/topology.txt", *topology); !e.empty()) return e;
  auto state = std::make_unique<geo::PatchState>();
  auto snap = std::make_unique<snapshot::Snapshot>();
  std::vector<WireSnapshot> seq;
  const double period = d.frequency_hz > 0 ? 1.0 / d.frequency_hz : 1.0;
  const int count = std::max(1, static_cast<int>(std::lround(period * rate_hz)));
  for (int i = 0; i < count; ++i) {
    const double t = i / rate_hz;
    make_demo_state(d, *topology, t, *state);
    snapshot::SnapshotInfo info;
    info.session_id = d.session_id;
    info.sequence = static_cast<std::uint64_t>(i + 1);
    info.capture_time_ns = static_cast<std::int64_t>(t * 1e9);
    info.publish_time_ns = info.capture_time_ns;
    const snapshot::CodecStatus st = snapshot::encode(*state, info, *snap);
    if (st != snapshot::CodecStatus::kOk)
      return "demo snapshot " + std::to_string(i) + ": " + std::string(snapshot::to_string(st));
    WireSnapshot bytes(proto::snapshot::wire_size(state->vertex_count));
    if (snapshot::to_bytes(*snap, bytes) == 0) return "demo: to_bytes failed";
    seq.push_back(std::move(bytes));
  }
  return write_snapshot_sequence(dir + "/snapshots.bin", seq);
}

}  // namespace imp::app
