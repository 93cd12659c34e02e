// Validation of every sample the target receives over DDS, before anything reaches the control
// loop (issue 6, "bad input"). Pure: no DDS entities, no threads, no I/O — unit tested and
// fuzzed on its own; target/dds/target_link.hpp calls it from the reader thread.
//
// MeshTopology → version, capacities, session ≠ 0, counts and sequence lengths, indices in
//                range, finite values, SCS triangles not degenerate or folded, manifold,
//                unit tangents (geo::validate_topology), HMAC + replay when a key is set.
// MeshSnapshot → a topology first, version, same session as the accepted topology, vertex
//                count = the topology's, byte length = 14 · count, finite header, quantisation
//                ranges (snapshot::check_header), sequence strictly increasing per session,
//                plausible timestamps, decoded state not degenerate (geo::validate_state),
//                HMAC bound to the session when a key is set.
// Task         → version, task id ≠ 0, enums, segment count, finite and ranged segment values,
//                path speed ≤ the task's and the target's limits, offset profile, gains,
//                keep-out polygons, HMAC + replay when a key is set.
// A rejection is counted once, under the first reason found; the last accepted sample stays in
// effect. Heavy (O(n) copies into ~0.3 MB buffers): the reader thread, never the tick.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "protocol/dds/messages.hpp"
#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/auth/hmac.hpp"
#include "shared/geometry/mesh_model.hpp"
#include "target/control/planner.hpp"

namespace imp::link {

/// Why a sample was rejected; the index into ControllerStatus_::rejected.
enum class RejectReason : std::uint8_t {
  kVersion = 0,      ///< protocol_version ≠ kProtocolVersion
  kCapacity,         ///< the sender's capacities differ from ours
  kSession,          ///< session id 0, or a snapshot of another session than the topology's
  kNoTopology,       ///< a snapshot before any accepted topology
  kSize,             ///< counts out of range or inconsistent with the sequence lengths
  kIndexOutOfRange,  ///< a triangle index or the seed vertex ≥ vertex count
  kNonFinite,        ///< NaN or Inf anywhere
  kDegenerate,       ///< a (near) zero-area or folded triangle (SCS, physical or DCS)
  kMesh,             ///< other mesh defects: repeated/unused vertex, non-manifold, tangent, normal
  kSequenceBackwards,  ///< snapshot sequence not above the last accepted one of the session
  kTimestamp,          ///< implausible capture/publish times
  kQuantization,       ///< bad snapshot scales/origins/quality (snapshot::check_header)
  kUnauthenticated,    ///< no tag although a key is configured
  kBadTag,             ///< the HMAC does not match
  kReplay,             ///< an authenticated counter that is not fresh
  kBadPath,            ///< task path: bad kind, non-positive duration, radius, too fast …
  kBadTaskParameter,   ///< task: id 0, space/group enum, offset profile, gains, limits, keep-out
  kValueOutOfRange,    ///< a finite value beyond its plausible range (coordinates, offsets)
  kCount
};
inline constexpr std::size_t kRejectReasonCount = static_cast<std::size_t>(RejectReason::kCount);
static_assert(kRejectReasonCount <= proto::dds::kRejectReasonCount,
              "ControllerStatus_::rejected has a slot for every reason");

[[nodiscard]] std::string_view to_string(RejectReason reason);

struct ValidationConfig {
  /// When set, Task and MeshTopology must carry a valid fresh HMAC, snapshots a valid HMAC.
  std::optional<auth::Key> key;
  /// publish_time − capture_time must lie in [0, this] [ns].
  std::int64_t max_pipeline_latency_ns = 1'000'000'000;
  /// When > 0, host and target share a clock (one PC, or PTP-synchronised): the publish time
  /// must lie within ± this of the receive time [ns]. 0 disables the check (separate clocks).
  std::int64_t max_clock_offset_ns = 0;
  /// Largest |coordinate| accepted in SCS/DCS and task paths [m].
  double max_canonical_extent_m = 10.0;
  /// The target's own limit on path speed along the surface [m/s].
  double max_path_speed_m_per_s = 0.5;
  /// Largest accepted segment duration [s] and normal offset [m].
  double max_segment_duration_s = 3600.0;
  double max_offset_m = 0.5;
  /// Largest accepted gains (stiffness, damping) [SI].
  double max_translational_stiffness = 1e5;
  double max_rotational_stiffness = 1e3;
  double max_damping = 1e4;
};

/// The received task as the controller takes it, with the limits that came with it.
struct ReceivedTask {
  std::uint64_t task_id = 0;
  control::Task task;
  double max_contact_force_n = 0.0;
  double max_speed_m_per_s = 0.0;
};

using RejectCounters = std::array<std::uint64_t, kRejectReasonCount>;

/// Validates samples, keeps the last accepted topology (for snapshots) and counts.
/// Construction allocates the work buffers (~1.5 MB); the check functions do not allocate
/// except inside OpenSSL when a key is configured and geo::validate_topology's scratch.
class SampleValidator {
 public:
  explicit SampleValidator(ValidationConfig config);
  ~SampleValidator();
  SampleValidator(const SampleValidator&) = delete;
  SampleValidator& operator=(const SampleValidator&) = delete;

  /// nullopt: accepted, and topology() holds it (a new session resets the snapshot sequence).
  [[nodiscard]] std::optional<RejectReason> check_topology(const proto::dds::MeshTopology& s);
  /// nullopt: accepted, and snapshot()/state() hold it. `receive_time_ns`: CLOCK_MONOTONIC.
  [[nodiscard]] std::optional<RejectReason> check_snapshot(const proto::dds::MeshSnapshot& s,
                                                           std::int64_t receive_time_ns);
  /// nullopt: accepted, and task() holds it.
  [[nodiscard]] std::optional<RejectReason> check_task(const proto::dds::Task& s);

  [[nodiscard]] bool has_topology() const { return has_topology_; }
  [[nodiscard]] const geo::PatchTopology& topology() const;
  [[nodiscard]] const proto::snapshot::Snapshot& snapshot() const;
  [[nodiscard]] const geo::PatchState& state() const;
  [[nodiscard]] const ReceivedTask& task() const;

  [[nodiscard]] const RejectCounters& rejected() const { return rejected_; }
  [[nodiscard]] std::uint64_t rejected(RejectReason r) const {
    return rejected_[static_cast<std::size_t>(r)];
  }
  [[nodiscard]] std::uint64_t accepted_topologies() const { return accepted_topologies_; }
  [[nodiscard]] std::uint64_t accepted_snapshots() const { return accepted_snapshots_; }
  [[nodiscard]] std::uint64_t accepted_tasks() const { return accepted_tasks_; }
  [[nodiscard]] const ValidationConfig& config() const { return config_; }

 private:
  std::optional<RejectReason> reject(RejectReason r);
  std::optional<RejectReason> topology_reason(const proto::dds::MeshTopology& s);
  std::optional<RejectReason> snapshot_reason(const proto::dds::MeshSnapshot& s,
                                              std::int64_t receive_time_ns);
  std::optional<RejectReason> task_reason(const proto::dds::Task& s);

  struct Buffers;
  ValidationConfig config_;
  std::unique_ptr<Buffers> b_;
  std::unique_ptr<auth::HmacSha256> mac_;
  auth::ReplayGuard topology_replay_;
  auth::ReplayGuard task_replay_;
  bool has_topology_ = false;
  bool has_snapshot_in_session_ = false;
  std::uint64_t last_sequence_ = 0;
  std::int64_t last_capture_ns_ = 0;
  RejectCounters rejected_{};
  std::uint64_t accepted_topologies_ = 0;
  std::uint64_t accepted_snapshots_ = 0;
  std::uint64_t accepted_tasks_ = 0;
};

/// Maps a mesh validation error to the reason counted for it.
[[nodiscard]] RejectReason reason_of(geo::MeshError e);

}  // namespace imp::link
