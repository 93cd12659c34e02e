#include "host/publish/host_publisher.hpp"

#include <sys/random.h>

#include <stdexcept>

#include "shared/dds/convert.hpp"
#include "shared/dds/entity.hpp"
#include "shared/dds/sample.hpp"
#include "shared/dds/signing.hpp"

namespace imp::host {

using proto::dds::ControllerStatus;
using proto::dds::MeshSnapshot;
using proto::dds::MeshTopology;
using proto::dds::Task;

std::uint64_t new_session_id() {
  std::uint64_t id = 0;
  while (id == 0) {
    if (getrandom(&id, sizeof(id), 0) != static_cast<ssize_t>(sizeof(id))) {
      throw std::runtime_error("publish: getrandom failed for the session id");
    }
  }
  return id;
}

void to_sample(const control::Task& task, std::uint64_t task_id, const TaskLimits& limits,
               Task& out) {
  dds::reserve_all(out);
  out.protocol_version = proto::kProtocolVersion;
  out.task_id = task_id;
  out.space = task.space == geo::Space::kScs ? 0 : 1;
  out.tangent_group = task.group == geo::TangentGroup::kAxisAligned ? 0 : 1;
  out.loop = task.path.loop;
  const std::uint32_t n = std::min<std::uint32_t>(
      task.path.segment_count, static_cast<std::uint32_t>(proto::kMaxPathSegments));
  out.segments._length = n;
  for (std::uint32_t i = 0; i < n; ++i) {
    const paths::Segment& s = task.path.segments[i];
    proto::dds::PathSegment& g = out.segments._buffer[i];
    g.kind = s.kind == paths::SegmentKind::kLine ? 0 : 1;
    g.a[0] = s.a.x();
    g.a[1] = s.a.y();
    g.b[0] = s.b.x();
    g.b[1] = s.b.y();
    g.radius_m = s.radius_m;
    g.angle0_rad = s.angle0_rad;
    g.sweep_rad = s.sweep_rad;
    g.duration_s = s.duration_s;
    g.offset0_m = s.offset0_m;
    g.offset1_m = s.offset1_m;
  }
  out.offset_start_m = task.offset.start_m;
  out.offset_rate_m_per_s = task.offset.rate_m_per_s;
  out.offset_delay_s = task.offset.delay_s;
  out.offset_min_m = task.offset.min_m;
  out.offset_max_m = task.offset.max_m;
  out.spin_rad = task.spin_rad;
  const auto put = [](const Eigen::Vector3d& v, double(&dst)[3]) {
    for (int k = 0; k < 3; ++k)
      dst[k] = v[k];
  };
  put(task.gains.k_translation_n_per_m, out.k_translation_n_per_m);
  put(task.gains.k_rotation_nm_per_rad, out.k_rotation_nm_per_rad);
  put(task.gains.d_translation_n_s_per_m, out.d_translation_n_s_per_m);
  put(task.gains.d_rotation_nm_s_per_rad, out.d_rotation_nm_s_per_rad);
  out.max_contact_force_n = limits.max_contact_force_n;
  out.max_speed_m_per_s = limits.max_speed_m_per_s;
  out.keep_out._length = 0;
  out.auth = {};
}

struct HostPublisher::Impl {
  explicit Impl(const PublisherConfig& c)
      : participant(static_cast<dds_domainid_t>(c.domain_id)),
        topology_topic(participant, imp_msg_dds__MeshTopology__desc, proto::dds::kTopologyTopic,
                       dds::TopicKind::kTopology, c.timing),
        snapshot_topic(participant, imp_msg_dds__MeshSnapshot__desc, proto::dds::kSnapshotTopic,
                       dds::TopicKind::kSnapshot, c.timing),
        task_topic(participant, imp_msg_dds__Task__desc, proto::dds::kTaskTopic,
                   dds::TopicKind::kTask, c.timing),
        status_topic(participant, imp_msg_dds__ControllerStatus__desc, proto::dds::kStatusTopic,
                     dds::TopicKind::kStatus, c.timing),
        topology_writer(participant, topology_topic),
        snapshot_writer(participant, snapshot_topic),
        task_writer(participant, task_topic),
        status_reader(participant, status_topic),
        topology_sample(imp_msg_dds__MeshTopology__desc),
        snapshot_sample(imp_msg_dds__MeshSnapshot__desc),
        task_sample(imp_msg_dds__Task__desc) {
    if (c.key) mac = std::make_unique<auth::HmacSha256>(*c.key);
    dds::reserve_all(topology_sample.get());
    dds::reserve_all(snapshot_sample.get());
    dds::reserve_all(task_sample.get());
  }
  dds::Participant participant;
  dds::Topic topology_topic;
  dds::Topic snapshot_topic;
  dds::Topic task_topic;
  dds::Topic status_topic;
  dds::Writer<MeshTopology> topology_writer;
  dds::Writer<MeshSnapshot> snapshot_writer;
  dds::Writer<Task> task_writer;
  dds::Reader<ControllerStatus> status_reader;
  dds::OwnedSample<MeshTopology> topology_sample;
  dds::OwnedSample<MeshSnapshot> snapshot_sample;
  dds::OwnedSample<Task> task_sample;
  std::unique_ptr<auth::HmacSha256> mac;
};

HostPublisher::HostPublisher(PublisherConfig config) : impl_(std::make_unique<Impl>(config)) {}

HostPublisher::~HostPublisher() = default;

bool HostPublisher::publish_topology(const geo::PatchTopology& topology) {
  if (topology.vertex_count > proto::kMaxPatchVertices ||
      topology.triangle_count > proto::kMaxPatchTriangles) {
    ++publish_errors_;
    return false;
  }
  dds::to_sample(topology, impl_->topology_sample.get());
  return publish(impl_->topology_sample.get());
}

bool HostPublisher::publish_snapshot(const proto::snapshot::Snapshot& snapshot) {
  if (snapshot.header.vertex_count > proto::kMaxPatchVertices) {
    ++publish_errors_;
    return false;
  }
  dds::to_sample(snapshot, impl_->snapshot_sample.get());
  return publish(impl_->snapshot_sample.get());
}

bool HostPublisher::publish_task(const control::Task& task, std::uint64_t task_id,
                                 const TaskLimits& limits) {
  to_sample(task, task_id, limits, impl_->task_sample.get());
  return publish(impl_->task_sample.get());
}

bool HostPublisher::publish(MeshTopology& sample, bool sign) {
  if (impl_->mac && sign) {
    counter_ = auth::next_counter(counter_);
    dds::sign(*impl_->mac, sample, counter_);
  }
  const bool ok = impl_->topology_writer.write(sample) == DDS_RETCODE_OK;
  if (!ok) ++publish_errors_;
  return ok;
}

bool HostPublisher::publish(MeshSnapshot& sample, bool sign) {
  if (impl_->mac && sign) dds::sign(*impl_->mac, sample);
  const bool ok = impl_->snapshot_writer.write(sample) == DDS_RETCODE_OK;
  if (ok) {
    ++snapshots_published_;
  } else {
    ++publish_errors_;
  }
  return ok;
}

bool HostPublisher::publish(Task& sample, bool sign) {
  if (impl_->mac && sign) {
    counter_ = auth::next_counter(counter_);
    dds::sign(*impl_->mac, sample, counter_);
  }
  const bool ok = impl_->task_writer.write(sample) == DDS_RETCODE_OK;
  if (!ok) ++publish_errors_;
  return ok;
}

bool HostPublisher::wait_for_target(std::int64_t timeout_ns) const {
  return impl_->topology_writer.wait_for_readers(1, timeout_ns) &&
         impl_->snapshot_writer.wait_for_readers(1, timeout_ns) &&
         impl_->task_writer.wait_for_readers(1, timeout_ns);
}

bool HostPublisher::take_status(ControllerStatus& out) {
  bool got = false;
  while (impl_->status_reader.take() == 1) {
    out = impl_->status_reader.sample();
    got = true;
  }
  return got;
}

}  // namespace imp::host
