// The file `imp host --out` writes until the DDS link carries the same data: the session's
// MeshTopology followed by every snapshot, in order.
//
// Layout (little-endian; docs/host.md):
//   8 bytes  "IMPSNAPF", u32 format version (1)
//   records: u32 kind (1 = topology, 2 = snapshot), u32 payload size, payload
//     topology: u64 session_id, u32 vertex_count, u32 triangle_count, u32 seed_vertex,
//               triangle_count × 3 × u16 vertex indices, vertex_count × 2 × f64 SCS (u, v) [m],
//               triangle_count × 2 × f64 Group B tangent (SCS)
//     snapshot: the snapshot's wire bytes (protocol/snapshot/snapshot_layout.hpp), as sent
// Host-side adapter: allocates, throws std::runtime_error naming the file on I/O or format
// errors.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/geometry/mesh_model.hpp"

namespace imp::host {

inline constexpr char kSnapshotFileMagic[8] = {'I', 'M', 'P', 'S', 'N', 'A', 'P', 'F'};
inline constexpr std::uint32_t kSnapshotFileVersion = 1;

class SnapshotFileWriter {
 public:
  /// Creates (truncates) `path` and writes the file header.
  explicit SnapshotFileWriter(const std::string& path);
  void write_topology(const geo::PatchTopology& topology);
  void write_snapshot(const proto::snapshot::Snapshot& snapshot);
  /// Flushes; throws if any write failed.
  void close();
  [[nodiscard]] std::uint64_t snapshots() const { return snapshots_; }
  [[nodiscard]] std::uint64_t bytes() const { return bytes_; }

 private:
  void record(std::uint32_t kind, const void* data, std::size_t size);
  std::string path_;
  std::ofstream out_;
  std::vector<unsigned char> buffer_;
  std::uint64_t snapshots_ = 0;
  std::uint64_t bytes_ = 0;
};

/// Everything in a snapshot file, in order. Snapshots are checked with the codec's
/// from_bytes() (a bad record throws, naming its index and the codec's reason).
struct SnapshotFile {
  std::vector<std::unique_ptr<geo::PatchTopology>> topologies;
  std::vector<std::unique_ptr<proto::snapshot::Snapshot>> snapshots;
};
[[nodiscard]] SnapshotFile read_snapshot_file(const std::string& path);

}  // namespace imp::host
