#include "shared/dds/qos.hpp"

#include <stdexcept>

namespace imp::dds {

std::string_view to_string(TopicKind kind) {
  switch (kind) {
    case TopicKind::kTopology:
      return "topology";
    case TopicKind::kTask:
      return "task";
    case TopicKind::kSnapshot:
      return "snapshot";
    case TopicKind::kStatus:
      return "status";
    case TopicKind::kCamera:
      return "camera";
  }
  return "unknown";
}

Qos make_qos(TopicKind kind, const LinkTiming& timing) {
  if (timing.snapshot_deadline_ns <= 0 || timing.liveliness_lease_ns <= 0 ||
      timing.reliable_max_blocking_ns < 0) {
    throw std::invalid_argument("dds: deadline and liveliness lease must be > 0");
  }
  Qos qos(dds_create_qos());
  if (!qos) throw std::runtime_error("dds: dds_create_qos failed");
  dds_qos_t* q = qos.get();
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  switch (kind) {
    case TopicKind::kTopology:
    case TopicKind::kTask:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, timing.reliable_max_blocking_ns);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, timing.liveliness_lease_ns);
      break;
    case TopicKind::kSnapshot:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_deadline(q, timing.snapshot_deadline_ns);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, timing.liveliness_lease_ns);
      break;
    case TopicKind::kStatus:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, timing.liveliness_lease_ns);
      break;
    case TopicKind::kCamera:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
  }
  return qos;
}

}  // namespace imp::dds
