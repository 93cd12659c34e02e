#include "host/snapshot/snapshot_builder.hpp"

#include <time.h>

#include <utility>

namespace imp::host {

std::int64_t monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

SnapshotBuilder::SnapshotBuilder(std::uint64_t session_id, Clock clock)
    : session_id_(session_id), clock_(clock ? std::move(clock) : Clock(&monotonic_now_ns)) {}

void SnapshotBuilder::start_session(std::uint64_t session_id) {
  session_id_ = session_id;
  next_sequence_ = 0;
}

snapshot::CodecStatus SnapshotBuilder::build(const geo::PatchState& state,
                                             std::int64_t capture_time_ns,
                                             const TrackingQuality& quality,
                                             proto::snapshot::Snapshot& out) {
  snapshot::SnapshotInfo info;
  info.session_id = session_id_;
  info.sequence = next_sequence_;
  info.capture_time_ns = capture_time_ns;
  info.visible_fraction = quality.visible_fraction;
  info.residual_m = quality.residual_m;
  info.publish_time_ns = clock_();
  const auto status = snapshot::encode(state, info, out);
  if (status == snapshot::CodecStatus::kOk) ++next_sequence_;
  return status;
}

}  // namespace imp::host
