#include "target/dds/target_link.hpp"

#include <numeric>
#include <stdexcept>

#include "shared/dds/convert.hpp"
#include "shared/dds/entity.hpp"
#include "shared/rt/clock.hpp"

namespace imp::link {

using proto::dds::ControllerStatus;
using proto::dds::MeshSnapshot;
using proto::dds::MeshTopology;
using proto::dds::Task;

std::uint64_t LinkCounters::rejected_total() const {
  return std::accumulate(rejected.begin(), rejected.end(), std::uint64_t{0});
}

struct TargetLink::Impl {
  explicit Impl(const LinkConfig& c)
      : validator(c.validation),
        participant(static_cast<dds_domainid_t>(c.domain_id)),
        topology_topic(participant, imp_msg_dds__MeshTopology__desc, proto::dds::kTopologyTopic,
                       dds::TopicKind::kTopology, c.timing),
        snapshot_topic(participant, imp_msg_dds__MeshSnapshot__desc, proto::dds::kSnapshotTopic,
                       dds::TopicKind::kSnapshot, c.timing),
        task_topic(participant, imp_msg_dds__Task__desc, proto::dds::kTaskTopic,
                   dds::TopicKind::kTask, c.timing),
        status_topic(participant, imp_msg_dds__ControllerStatus__desc, proto::dds::kStatusTopic,
                     dds::TopicKind::kStatus, c.timing),
        topology_reader(participant, topology_topic),
        snapshot_reader(participant, snapshot_topic),
        task_reader(participant, task_topic),
        status_writer(participant, status_topic),
        waitset(participant) {
    dds::reserve_all(topology_reader.sample());
    dds::reserve_all(snapshot_reader.sample());
    dds::reserve_all(task_reader.sample());
    waitset.attach_reader(topology_reader.handle());
    waitset.attach_reader(task_reader.handle());
    waitset.attach_reader(snapshot_reader.handle(),
                          DDS_LIVELINESS_CHANGED_STATUS | DDS_REQUESTED_DEADLINE_MISSED_STATUS);
  }
  SampleValidator validator;
  dds::Participant participant;
  dds::Topic topology_topic;
  dds::Topic snapshot_topic;
  dds::Topic task_topic;
  dds::Topic status_topic;
  dds::Reader<MeshTopology> topology_reader;
  dds::Reader<MeshSnapshot> snapshot_reader;
  dds::Reader<Task> task_reader;
  dds::Writer<ControllerStatus> status_writer;
  dds::WaitSet waitset;
  ControllerStatus status{};
  std::uint32_t last_deadline_total = 0;
};

TargetLink::TargetLink(LinkConfig config, LinkHooks hooks)
    : config_(std::move(config)), hooks_(std::move(hooks)) {
  if (config_.status_period_ns <= 0) {
    throw std::invalid_argument("link: status_period_ns must be > 0");
  }
  impl_ = std::make_unique<Impl>(config_);
}

TargetLink::~TargetLink() {
  stop();
}

void TargetLink::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void TargetLink::stop() {
  if (!running_.exchange(false)) return;
  impl_->waitset.wake();
  if (thread_.joinable()) thread_.join();
}

void TargetLink::run() {
  while (running_.load(std::memory_order_acquire))
    poll_once(config_.status_period_ns);
}

void TargetLink::poll_once(std::int64_t timeout_ns) {
  const std::int64_t now = rt::monotonic_ns();
  const std::int64_t until_status = next_status_ns_ - now;
  (void)impl_->waitset.wait(std::max<std::int64_t>(0, std::min(timeout_ns, until_status)));
  const std::int64_t t = rt::monotonic_ns();
  update_health();
  process_all(t);
  if (t >= next_status_ns_) {
    publish_status(t);
    next_status_ns_ = t + config_.status_period_ns;
  }
}

void TargetLink::update_health() {
  const dds::ReaderHealth h = impl_->snapshot_reader.health();
  const std::int32_t before = alive_hosts_.exchange(h.alive_writers);
  if (h.deadline_missed_total != impl_->last_deadline_total) {
    const std::uint64_t missed = h.deadline_missed_total - impl_->last_deadline_total;
    deadline_missed_.fetch_add(missed);
    impl_->last_deadline_total = h.deadline_missed_total;
  }
  if (before > 0 && h.alive_writers == 0) {
    host_lost_.fetch_add(1);
    if (hooks_.on_host_liveliness) hooks_.on_host_liveliness(false);
  } else if (before == 0 && h.alive_writers > 0) {
    if (hooks_.on_host_liveliness) hooks_.on_host_liveliness(true);
  }
}

void TargetLink::process_all(std::int64_t now_ns) {
  SampleValidator& v = impl_->validator;
  const auto count = [this](std::optional<RejectReason> r) {
    if (r) rejected_[static_cast<std::size_t>(*r)].fetch_add(1, std::memory_order_relaxed);
    return !r;
  };
  // Topology first: a snapshot of a new session needs it.
  while (impl_->topology_reader.take() == 1) {
    if (count(v.check_topology(impl_->topology_reader.sample()))) {
      accepted_[0].fetch_add(1);
      if (hooks_.on_topology && !hooks_.on_topology(v.topology())) refused_.fetch_add(1);
    }
  }
  while (impl_->task_reader.take() == 1) {
    if (count(v.check_task(impl_->task_reader.sample()))) {
      accepted_[2].fetch_add(1);
      if (hooks_.on_task && !hooks_.on_task(v.task())) refused_.fetch_add(1);
    }
  }
  while (impl_->snapshot_reader.take() == 1) {
    if (count(v.check_snapshot(impl_->snapshot_reader.sample(), now_ns))) {
      accepted_[1].fetch_add(1);
      if (hooks_.on_snapshot && !hooks_.on_snapshot(v.snapshot(), v.state())) {
        refused_.fetch_add(1);
      }
    }
  }
}

void TargetLink::publish_status(std::int64_t now_ns) {
  ControllerStatus& s = impl_->status;
  s = ControllerStatus{};
  s.active_triangle = -1;
  s.desired_orientation_xyzw[3] = 1.0;
  s.measured_orientation_xyzw[3] = 1.0;
  s.snapshot_age_ns = -1;
  if (hooks_.fill_status) hooks_.fill_status(s);
  s.protocol_version = proto::kProtocolVersion;
  s.stamp_ns = now_ns;
  const LinkCounters c = counters();
  s.accepted_topologies = c.accepted_topologies;
  s.accepted_snapshots = c.accepted_snapshots;
  s.accepted_tasks = c.accepted_tasks;
  for (std::size_t i = 0; i < kRejectReasonCount; ++i)
    s.rejected[i] = c.rejected[i];
  s.host_lost_events = c.host_lost_events;
  if (impl_->status_writer.write(s) == DDS_RETCODE_OK) status_published_.fetch_add(1);
}

LinkCounters TargetLink::counters() const {
  LinkCounters c;
  c.accepted_topologies = accepted_[0].load();
  c.accepted_snapshots = accepted_[1].load();
  c.accepted_tasks = accepted_[2].load();
  c.refused = refused_.load();
  c.host_lost_events = host_lost_.load() + deadline_missed_.load();
  c.deadline_missed = deadline_missed_.load();
  c.status_published = status_published_.load();
  c.alive_hosts = alive_hosts_.load();
  for (std::size_t i = 0; i < kRejectReasonCount; ++i)
    c.rejected[i] = rejected_[i].load();
  return c;
}

}  // namespace imp::link
