#include "host/pipeline/snapshot_file.hpp"

#include <cstring>
#include <iterator>
#include <stdexcept>

#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::host {

namespace {

constexpr std::uint32_t kTopology = 1;
constexpr std::uint32_t kSnapshot = 2;

template <class T>
void put(std::vector<unsigned char>& b, const T& v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}

class Cursor {
 public:
  Cursor(const std::vector<unsigned char>& b, std::size_t begin, std::size_t end,
         const std::string& where)
      : b_(b), at_(begin), end_(end), where_(where) {}
  template <class T>
  T get() {
    if (end_ - at_ < sizeof(T)) throw std::runtime_error(where_ + ": record truncated");
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  [[nodiscard]] bool done() const { return at_ == end_; }

 private:
  const std::vector<unsigned char>& b_;
  std::size_t at_;
  std::size_t end_;
  const std::string& where_;
};

}  // namespace

SnapshotFileWriter::SnapshotFileWriter(const std::string& path)
    : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  out_.write(kSnapshotFileMagic, sizeof kSnapshotFileMagic);
  out_.write(reinterpret_cast<const char*>(&kSnapshotFileVersion), sizeof kSnapshotFileVersion);
  bytes_ = sizeof kSnapshotFileMagic + sizeof kSnapshotFileVersion;
  buffer_.reserve(proto::snapshot::wire_size(proto::kMaxPatchVertices));
}

void SnapshotFileWriter::record(std::uint32_t kind, const void* data, std::size_t size) {
  const auto size32 = static_cast<std::uint32_t>(size);
  out_.write(reinterpret_cast<const char*>(&kind), sizeof kind);
  out_.write(reinterpret_cast<const char*>(&size32), sizeof size32);
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out_) throw std::runtime_error(path_ + ": write failed");
  bytes_ += 8 + size;
}

void SnapshotFileWriter::write_topology(const geo::PatchTopology& t) {
  buffer_.clear();
  put(buffer_, t.session_id);
  put(buffer_, t.vertex_count);
  put(buffer_, t.triangle_count);
  put(buffer_, t.seed_vertex);
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    for (const auto v : t.triangles[k]) put(buffer_, v);
  }
  for (std::uint32_t v = 0; v < t.vertex_count; ++v) {
    put(buffer_, t.uv_scs[v].x());
    put(buffer_, t.uv_scs[v].y());
  }
  for (std::uint32_t k = 0; k < t.triangle_count; ++k) {
    put(buffer_, t.principal_tangent_scs[k].x());
    put(buffer_, t.principal_tangent_scs[k].y());
  }
  record(kTopology, buffer_.data(), buffer_.size());
}

void SnapshotFileWriter::write_snapshot(const proto::snapshot::Snapshot& s) {
  const std::uint32_t n = s.header.vertex_count;
  if (n == 0 || n > proto::kMaxPatchVertices) {
    throw std::runtime_error(path_ + ": snapshot with vertex count " + std::to_string(n));
  }
  record(kSnapshot, &s, proto::snapshot::wire_size(n));
  ++snapshots_;
}

void SnapshotFileWriter::close() {
  out_.flush();
  if (!out_) throw std::runtime_error(path_ + ": write failed");
  out_.close();
}

SnapshotFile read_snapshot_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
  if (b.size() < 12 || std::memcmp(b.data(), kSnapshotFileMagic, 8) != 0) {
    throw std::runtime_error(path + ": not a snapshot file (bad magic)");
  }
  std::uint32_t version = 0;
  std::memcpy(&version, b.data() + 8, 4);
  if (version != kSnapshotFileVersion) {
    throw std::runtime_error(path + ": format version " + std::to_string(version) +
                             ", expected " + std::to_string(kSnapshotFileVersion));
  }
  SnapshotFile f;
  std::size_t at = 12;
  std::size_t index = 0;
  while (at < b.size()) {
    const std::string where = path + ": record " + std::to_string(index);
    if (b.size() - at < 8) throw std::runtime_error(where + ": truncated header");
    std::uint32_t kind = 0;
    std::uint32_t size = 0;
    std::memcpy(&kind, b.data() + at, 4);
    std::memcpy(&size, b.data() + at + 4, 4);
    at += 8;
    if (b.size() - at < size) throw std::runtime_error(where + ": truncated payload");
    if (kind == kTopology) {
      Cursor c(b, at, at + size, where);
      auto t = std::make_unique<geo::PatchTopology>();
      t->session_id = c.get<std::uint64_t>();
      t->vertex_count = c.get<std::uint32_t>();
      t->triangle_count = c.get<std::uint32_t>();
      t->seed_vertex = c.get<std::uint32_t>();
      if (t->vertex_count > geo::kMaxVertices || t->triangle_count > geo::kMaxTriangles) {
        throw std::runtime_error(where + ": topology over capacity");
      }
      for (std::uint32_t k = 0; k < t->triangle_count; ++k) {
        for (auto& v : t->triangles[k]) v = c.get<geo::VertexIndex>();
      }
      for (std::uint32_t v = 0; v < t->vertex_count; ++v) {
        t->uv_scs[v].x() = c.get<double>();
        t->uv_scs[v].y() = c.get<double>();
      }
      for (std::uint32_t k = 0; k < t->triangle_count; ++k) {
        t->principal_tangent_scs[k].x() = c.get<double>();
        t->principal_tangent_scs[k].y() = c.get<double>();
      }
      if (!c.done()) throw std::runtime_error(where + ": topology record has trailing bytes");
      const geo::Validation v = geo::validate_topology(*t);
      if (!v.ok()) {
        throw std::runtime_error(where + ": invalid topology: " +
                                 std::string(geo::to_string(v.error)));
      }
      f.topologies.push_back(std::move(t));
    } else if (kind == kSnapshot) {
      auto s = std::make_unique<proto::snapshot::Snapshot>();
      const auto status = snapshot::from_bytes(
          std::span<const std::byte>(reinterpret_cast<const std::byte*>(b.data() + at), size), *s);
      if (status != snapshot::CodecStatus::kOk) {
        throw std::runtime_error(where + ": " + std::string(snapshot::to_string(status)));
      }
      if (proto::snapshot::wire_size(s->header.vertex_count) != size) {
        throw std::runtime_error(where + ": payload size does not match the vertex count");
      }
      f.snapshots.push_back(std::move(s));
    } else {
      throw std::runtime_error(where + ": unknown record kind " + std::to_string(kind));
    }
    at += size;
    ++index;
  }
  return f;
}

}  // namespace imp::host
