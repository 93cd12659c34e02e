// The host's DDS writers: MeshTopology (once per tracking session, transient-local), MeshSnapshot
// (camera rate, best effort — never blocks), Task (transient-local), and a ControllerStatus
// reader to see the target. With a key configured, Task and MeshTopology carry an HMAC-SHA256
// over their content and a strictly increasing counter, and each snapshot an HMAC binding it to
// the session (docs/security.md).
//
//   HostPublisher pub(config);
//   pub.publish_topology(topology);          // new session: topology.session_id = new_session_id()
//   pub.publish_snapshot(snapshot);          // header.session_id must be the topology's
//   pub.publish_task(task, task_id);
//
// host/: exceptions on configuration failures; publish_*() return false (and count) on a DDS
// error so the camera loop keeps running.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "protocol/dds/messages.hpp"
#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/auth/hmac.hpp"
#include "shared/dds/qos.hpp"
#include "shared/geometry/mesh_model.hpp"
#include "target/control/planner.hpp"

namespace imp::host {

struct PublisherConfig {
  std::optional<auth::Key> key;  ///< sign Task, MeshTopology and snapshots when set
  dds::LinkTiming timing;
  std::uint32_t domain_id = 0xFFFFFFFFu;  ///< DDS_DOMAIN_DEFAULT
};

/// Limits published with a task (the target checks the path against them).
struct TaskLimits {
  double max_contact_force_n = 20.0;
  double max_speed_m_per_s = 0.2;
};

/// A random non-zero 64-bit session id (getrandom).
[[nodiscard]] std::uint64_t new_session_id();

/// Fills a Task sample from a controller task (used by the publisher and by tests).
void to_sample(const control::Task& task, std::uint64_t task_id, const TaskLimits& limits,
               proto::dds::Task& out);

class HostPublisher {
 public:
  explicit HostPublisher(PublisherConfig config);
  ~HostPublisher();
  HostPublisher(const HostPublisher&) = delete;
  HostPublisher& operator=(const HostPublisher&) = delete;

  bool publish_topology(const geo::PatchTopology& topology);
  bool publish_snapshot(const proto::snapshot::Snapshot& snapshot);
  bool publish_task(const control::Task& task, std::uint64_t task_id,
                    const TaskLimits& limits = {});

  /// Raw samples, for tools and tests that craft messages (still signed when a key is set
  /// and `sign` is true).
  bool publish(proto::dds::MeshTopology& sample, bool sign = true);
  bool publish(proto::dds::MeshSnapshot& sample, bool sign = true);
  bool publish(proto::dds::Task& sample, bool sign = true);

  /// Waits until the target's readers are matched (discovery), up to `timeout_ns`.
  [[nodiscard]] bool wait_for_target(std::int64_t timeout_ns) const;
  /// Takes the newest ControllerStatus if one arrived since the last call.
  [[nodiscard]] bool take_status(proto::dds::ControllerStatus& out);

  [[nodiscard]] std::uint64_t snapshots_published() const { return snapshots_published_; }
  [[nodiscard]] std::uint64_t publish_errors() const { return publish_errors_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t counter_ = 0;
  std::uint64_t snapshots_published_ = 0;
  std::uint64_t publish_errors_ = 0;
};

}  // namespace imp::host
