// The target's DDS adapter: subscribes to MeshTopology, MeshSnapshot and Task, validates every
// sample (sample_validation.hpp) on its own non-real-time thread and hands accepted ones to the
// controller's producer API through hooks; publishes ControllerStatus at a fixed period; watches
// the snapshot writer's liveliness and deadline to notice a dead or silent host.
//
//   TargetLink link(config, hooks);   // configuration: participant, topics, readers, writer
//   link.start();                     // the reader thread
//   ...                               // control loop runs independently (it never waits here)
//   link.stop();
//
// The control thread never calls into this class: the hooks are called on the link thread and
// must hand data over lock-free (Controller::offer_topology/offer_snapshot/set_task do).
// Counters are atomics, readable from any thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>

#include "protocol/dds/messages.hpp"
#include "shared/dds/qos.hpp"
#include "target/dds/sample_validation.hpp"

namespace imp::link {

struct LinkConfig {
  ValidationConfig validation;
  dds::LinkTiming timing;
  std::int64_t status_period_ns = 20'000'000;  ///< ControllerStatus at 50 Hz
  std::uint32_t domain_id = 0xFFFFFFFFu;       ///< DDS_DOMAIN_DEFAULT
};

/// What the link calls on its thread. Each returns true when the controller took the input
/// (false counts as `refused`, e.g. the controller's own checks). Any hook may be empty.
struct LinkHooks {
  std::function<bool(const geo::PatchTopology&)> on_topology;
  std::function<bool(const proto::snapshot::Snapshot&, const geo::PatchState&)> on_snapshot;
  std::function<bool(const ReceivedTask&)> on_task;
  /// Fills the controller's part of the status (mode, poses, torques, timing). The link adds
  /// protocol version, stamp and its counters, and publishes.
  std::function<void(proto::dds::ControllerStatus&)> fill_status;
  /// Called when the snapshot writer's liveliness is lost (false) or regained (true).
  std::function<void(bool alive)> on_host_liveliness;
};

struct LinkCounters {
  std::uint64_t accepted_topologies = 0;
  std::uint64_t accepted_snapshots = 0;
  std::uint64_t accepted_tasks = 0;
  std::uint64_t refused = 0;           ///< accepted by validation, refused by a hook
  std::uint64_t host_lost_events = 0;  ///< liveliness lost + deadline missed events
  std::uint64_t deadline_missed = 0;
  std::uint64_t status_published = 0;
  std::int32_t alive_hosts = 0;  ///< snapshot writers alive now
  RejectCounters rejected{};
  [[nodiscard]] std::uint64_t rejected_total() const;
};

class TargetLink {
 public:
  /// Configuration time: creates the participant (CYCLONEDDS_URI), topics, readers and the
  /// status writer. @throws dds::DdsError / std::invalid_argument.
  TargetLink(LinkConfig config, LinkHooks hooks);
  ~TargetLink();  ///< stops the thread
  TargetLink(const TargetLink&) = delete;
  TargetLink& operator=(const TargetLink&) = delete;

  void start();
  void stop();

  /// One iteration without the thread (tests): waits up to `timeout_ns` for data, processes
  /// everything available, publishes status when due. Do not mix with start().
  void poll_once(std::int64_t timeout_ns);

  [[nodiscard]] LinkCounters counters() const;
  /// True when at least one snapshot writer is alive.
  [[nodiscard]] bool host_alive() const { return alive_hosts_.load() > 0; }

 private:
  struct Impl;
  void run();
  void process_all(std::int64_t now_ns);
  void update_health();
  void publish_status(std::int64_t now_ns);

  LinkConfig config_;
  LinkHooks hooks_;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::int32_t> alive_hosts_{0};
  // counters published by the link thread
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> host_lost_{0};
  std::atomic<std::uint64_t> deadline_missed_{0};
  std::atomic<std::uint64_t> status_published_{0};
  std::atomic<std::uint64_t> accepted_[3]{};
  std::array<std::atomic<std::uint64_t>, kRejectReasonCount> rejected_{};
  std::int64_t next_status_ns_ = 0;
};

}  // namespace imp::link
