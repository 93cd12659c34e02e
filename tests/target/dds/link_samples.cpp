#include "tests/target/dds/link_samples.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "shared/dds/convert.hpp"
#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::test {

void set_snapshot(LinkSamples& s, std::uint64_t sequence, std::int64_t capture_ns) {
  snapshot::SnapshotInfo info;
  info.session_id = s.patch->topology.session_id;
  info.sequence = sequence;
  info.capture_time_ns = capture_ns;
  info.publish_time_ns = capture_ns + 10'000'000;
  info.visible_fraction = 0.9;
  info.residual_m = 0.001;
  const auto status = snapshot::encode(s.patch->state, info, *s.snapshot);
  ASSERT_EQ(status, snapshot::CodecStatus::kOk) << snapshot::to_string(status);
  dds::to_sample(*s.snapshot, s.snap.get());
}

std::unique_ptr<LinkSamples> make_link_samples(std::uint64_t session_id, std::uint64_t sequence,
                                               std::int64_t capture_ns) {
  auto s = std::make_unique<LinkSamples>();
  s->patch = make_grid_patch(12, 12, 0.06, 0.2, 7);
  s->patch->topology.session_id = session_id;
  s->snapshot = std::make_unique<proto::snapshot::Snapshot>();
  dds::to_sample(s->patch->topology, s->topology.get());
  set_snapshot(*s, sequence, capture_ns);

  proto::dds::Task& t = s->task.get();
  dds::reserve_all(t);
  t.protocol_version = proto::kProtocolVersion;
  t.task_id = 42;
  t.space = 1;
  t.tangent_group = 0;
  t.loop = true;
  t.segments._length = 1;
  proto::dds::PathSegment& g = t.segments._buffer[0];
  g = {};
  g.kind = 1;
  g.radius_m = 0.02;
  g.sweep_rad = 2 * std::numbers::pi;
  g.duration_s = 2 * std::numbers::pi * 0.02 / 0.02;  // 2 cm/s
  t.offset_min_m = -0.1;
  t.offset_max_m = 0.1;
  for (int k = 0; k < 3; ++k) {
    t.k_translation_n_per_m[k] = 500;
    t.k_rotation_nm_per_rad[k] = 3;
    t.d_translation_n_s_per_m[k] = 20;
    t.d_rotation_nm_s_per_rad[k] = 0.03;
  }
  t.max_contact_force_n = 20;
  t.max_speed_m_per_s = 0.05;
  t.auth = {};
  return s;
}

}  // namespace imp::test
