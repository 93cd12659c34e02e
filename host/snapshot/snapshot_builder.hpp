// The host side of the compact mesh snapshot: fills the header fields that come from the
// pipeline (session, sequence number, capture time, tracking quality, publish time) around the
// quantised patch state of shared/snapshot/snapshot_codec.hpp.
//
//   SnapshotBuilder builder(session_id, clock);
//   auto status = builder.build(state, frame.capture_time_ns, {visible_fraction, residual_m}, snapshot);
//   if (status == CodecStatus::kOk) publisher.write(snapshot);   // wire_size(vertex_count) bytes
//
// The sequence number counts successfully built snapshots of a session from 0; a failed build
// does not consume one (so the target sees gaps only for snapshots lost in transport).
#pragma once

#include <cstdint>
#include <functional>

#include "shared/geometry/mesh_model.hpp"
#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::host {

/// Tracking quality of one frame, as the FEM tracker reports it.
struct TrackingQuality {
  double visible_fraction = 1.0;  ///< fraction of patch vertices the camera saw [0, 1]
  double residual_m = 0.0;        ///< RMS distance between cloud and tracked surface [m]
};

class SnapshotBuilder {
 public:
  /// Returns the run clock's current time [ns]; the same clock stamps camera frames
  /// (RgbdFrame::capture_time_ns), so that capture → publish latencies are meaningful.
  using Clock = std::function<std::int64_t()>;

  /// @param clock  called once per build() for the publish time; default: CLOCK_MONOTONIC
  explicit SnapshotBuilder(std::uint64_t session_id, Clock clock = {});

  /// Quantises `state` into `out` with this session's next sequence number.
  /// @note allocation-free (the clock is called, not copied)
  [[nodiscard]] snapshot::CodecStatus build(const geo::PatchState& state,
                                            std::int64_t capture_time_ns,
                                            const TrackingQuality& quality,
                                            proto::snapshot::Snapshot& out);

  /// A new tracking session (new topology): the sequence restarts at 0.
  void start_session(std::uint64_t session_id);

  [[nodiscard]] std::uint64_t session_id() const { return session_id_; }
  /// The sequence number the next successful build() will use.
  [[nodiscard]] std::uint64_t next_sequence() const { return next_sequence_; }

 private:
  std::uint64_t session_id_ = 0;
  std::uint64_t next_sequence_ = 0;
  Clock clock_;
};

/// CLOCK_MONOTONIC in nanoseconds, the default run clock of a real-time (not simulated) run.
[[nodiscard]] std::int64_t monotonic_now_ns();

}  // namespace imp::host
