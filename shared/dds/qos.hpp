// The QoS of each imp topic (DESIGN.md section 4), in one place for writers and readers.
//
//   topology   reliable, transient-local, KEEP_LAST 1         (late joiners get the session)
//   task       reliable, transient-local, KEEP_LAST 1
//   snapshot   best effort, volatile, KEEP_LAST 1, deadline + automatic liveliness
//              (latest value; a best-effort writer never blocks; the reader learns of a dead or
//              silent host from the liveliness lease and the deadline)
//   status     best effort, volatile, KEEP_LAST 1, automatic liveliness (host sees a dead target)
//   camera     best effort, volatile, KEEP_LAST 1
// Configuration time only (allocates).
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>

#include <dds/dds.h>

namespace imp::dds {

enum class TopicKind : std::uint8_t { kTopology, kTask, kSnapshot, kStatus, kCamera };

[[nodiscard]] std::string_view to_string(TopicKind kind);

/// Timing of the link's failure detection.
struct LinkTiming {
  std::int64_t snapshot_deadline_ns = 200'000'000;     ///< max gap between snapshots (6 frames)
  std::int64_t liveliness_lease_ns = 500'000'000;      ///< a writer silent this long is dead
  std::int64_t reliable_max_blocking_ns = 50'000'000;  ///< write() of a reliable topic
};

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};
using Qos = std::unique_ptr<dds_qos_t, QosDeleter>;

/// The QoS of `kind` for its writers and readers (the same object serves both: the deadline and
/// liveliness offered by a writer must be at least as strict as those a reader requests, and
/// equal values match).
[[nodiscard]] Qos make_qos(TopicKind kind, const LinkTiming& timing = {});

}  // namespace imp::dds
