// File formats the target reads until the DDS link feeds it (and the dry-run demo writes):
//
//   topology file (text, "imp-topology 1"): the MeshTopology of one session
//     imp-topology 1
//     session <id>
//     counts <vertices> <triangles> <seed>
//     v <u> <v>                         × vertices   (SCS coordinates [m])
//     t <i> <j> <k> <tu> <tv>           × triangles  (vertex indices, Group B tangent in SCS)
//
//   host file (binary, "IMPSNAPF"): what `imp host --out` writes — topology + snapshots in one
//     file (layout in host/pipeline/snapshot_file.hpp); read here without linking host/.
//
//   snapshot sequence file (binary, "IMPSNAP1"): compact wire snapshots (protocol/snapshot),
//     8-byte magic, then records of  uint32 little-endian byte count + that many wire bytes.
//     A player re-stamps capture times with its own clock and loops the sequence.
//
// A synthetic source for demos and tests: a breathing sphere cap (the paper's balloon) with an
// exact log-map SCS and DCS. Configuration time only (allocates, errors as text).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/geometry/mesh_model.hpp"

namespace imp::app {

[[nodiscard]] std::string write_topology_file(const std::string& path,
                                              const geo::PatchTopology& topology);
/// Reads and validates (geo::validate_topology); empty string on success.
[[nodiscard]] std::string read_topology_file(const std::string& path, geo::PatchTopology& topology);

using WireSnapshot = std::vector<std::byte>;
[[nodiscard]] std::string write_snapshot_sequence(const std::string& path,
                                                  const std::vector<WireSnapshot>& snapshots);
/// Reads every record and checks each header (snapshot::from_bytes); empty string on success.
[[nodiscard]] std::string read_snapshot_sequence(const std::string& path,
                                                 std::vector<WireSnapshot>& snapshots);

/// Reads the file `imp host --out` writes (host/pipeline/snapshot_file.hpp, "IMPSNAPF" v1): the
/// session's topology record and every snapshot record. The topology is validated, each
/// snapshot header checked; empty string on success, else the problem naming the file/record.
[[nodiscard]] std::string read_host_snapshot_file(const std::string& path,
                                                  geo::PatchTopology& topology,
                                                  std::vector<WireSnapshot>& snapshots);

struct SphereCapDemo {
  geo::Vec3 center_m{0.26, 0.025, 0.08};
  double radius_m = 0.10;      ///< R at rest (the SCS is flattened at this radius)
  double amplitude_m = 0.005;  ///< R(t) = radius + amplitude·sin(2π f t)
  double frequency_hz = 0.25;
  double cap_radius_m = 0.045;  ///< geodesic radius of the patch at rest
  double edge_m = 0.004;        ///< lattice spacing in SCS
  std::uint64_t session_id = 1;
};

/// The patch topology of the demo (a triangular lattice disc in SCS, seed at the origin).
[[nodiscard]] std::string make_demo_topology(const SphereCapDemo& demo, geo::PatchTopology& out);
/// The state at time t: positions and normals on the sphere of radius R(t), DCS = SCS·R(t)/R.
void make_demo_state(const SphereCapDemo& demo, const geo::PatchTopology& topology, double t_s,
                     geo::PatchState& out);
/// Writes DIR/topology.txt and DIR/snapshots.bin (one period at `rate_hz`).
[[nodiscard]] std::string write_demo_files(const SphereCapDemo& demo, const std::string& dir,
                                           double rate_hz);

}  // namespace imp::app
