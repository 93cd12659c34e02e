// The target's sample validation: every kind of bad sample is rejected under its own reason and
// counted once; valid ones pass; a rejected sample leaves the last accepted one in effect;
// authentication (HMAC, replay) when a key is configured.
#include "target/dds/sample_validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

#include "shared/dds/signing.hpp"
#include "tests/target/dds/link_samples.hpp"

namespace imp::link {
namespace {

using test::LinkSamples;
using test::make_link_samples;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

auth::Key test_key(std::uint8_t fill) {
  auth::Key k;
  k.size = 32;
  for (std::size_t i = 0; i < k.size; ++i)
    k.bytes[i] = static_cast<std::uint8_t>(fill + i);
  return k;
}

std::uint64_t total(const SampleValidator& v) {
  return std::accumulate(v.rejected().begin(), v.rejected().end(), std::uint64_t{0});
}

class SampleValidation : public ::testing::Test {
 protected:
  void SetUp() override { s_ = make_link_samples(77); }
  std::unique_ptr<LinkSamples> s_;
  SampleValidator v_{ValidationConfig{}};

  // Expects `reason` for the topology, counted once, and nothing else counted.
  void expect_topology_rejected(RejectReason reason) {
    const std::uint64_t before = total(v_);
    const auto r = v_.check_topology(s_->topology.get());
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(*r, reason) << to_string(*r) << " instead of " << to_string(reason);
    EXPECT_EQ(total(v_), before + 1);
    EXPECT_GE(v_.rejected(reason), 1U);
  }
  void expect_snapshot_rejected(RejectReason reason, std::int64_t now = 1'020'000'000) {
    const std::uint64_t before = total(v_);
    const auto r = v_.check_snapshot(s_->snap.get(), now);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(*r, reason) << to_string(*r) << " instead of " << to_string(reason);
    EXPECT_EQ(total(v_), before + 1);
  }
  void expect_task_rejected(RejectReason reason) {
    const auto r = v_.check_task(s_->task.get());
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(*r, reason) << to_string(*r) << " instead of " << to_string(reason);
  }
};

TEST_F(SampleValidation, AcceptsValidTopologySnapshotAndTask) {
  EXPECT_FALSE(v_.check_topology(s_->topology.get()).has_value());
  ASSERT_TRUE(v_.has_topology());
  EXPECT_EQ(v_.topology().vertex_count, s_->patch->topology.vertex_count);
  EXPECT_EQ(v_.topology().triangles[5], s_->patch->topology.triangles[5]);
  EXPECT_FALSE(v_.check_snapshot(s_->snap.get(), 1'020'000'000).has_value());
  // The decoded state is the fixture's within the codec's bound (≤ 0.05 mm).
  for (std::uint32_t i = 0; i < s_->patch->state.vertex_count; ++i) {
    EXPECT_LT((v_.state().position[i] - s_->patch->state.position[i]).norm(), 5e-5);
  }
  EXPECT_FALSE(v_.check_task(s_->task.get()).has_value());
  EXPECT_EQ(v_.task().task_id, 42U);
  EXPECT_EQ(v_.task().task.path.segment_count, 1U);
  EXPECT_EQ(v_.task().task.space, geo::Space::kDcs);
  EXPECT_NEAR(v_.task().task.path.duration_s, 2 * M_PI, 1e-12);
  EXPECT_EQ(total(v_), 0U);
  EXPECT_EQ(v_.accepted_topologies(), 1U);
  EXPECT_EQ(v_.accepted_snapshots(), 1U);
  EXPECT_EQ(v_.accepted_tasks(), 1U);
}

TEST_F(SampleValidation, RejectsSnapshotBeforeTopology) {
  expect_snapshot_rejected(RejectReason::kNoTopology);
}

TEST_F(SampleValidation, RejectsEachKindOfBadTopology) {
  auto& t = s_->topology.get();
  t.protocol_version = 99;
  expect_topology_rejected(RejectReason::kVersion);
  t.protocol_version = proto::kProtocolVersion;

  t.max_vertices = 1024;
  expect_topology_rejected(RejectReason::kCapacity);
  t.max_vertices = proto::kMaxPatchVertices;

  t.session_id = 0;
  expect_topology_rejected(RejectReason::kSession);
  t.session_id = 77;

  t.triangles._length -= 3;  // one triangle fewer than triangle_count
  expect_topology_rejected(RejectReason::kSize);
  t.triangles._length += 3;
  t.vertex_count = 70000;
  expect_topology_rejected(RejectReason::kSize);
  t.vertex_count = s_->patch->topology.vertex_count;

  const std::uint16_t saved = t.triangles._buffer[7];
  t.triangles._buffer[7] = static_cast<std::uint16_t>(t.vertex_count);
  expect_topology_rejected(RejectReason::kIndexOutOfRange);
  t.triangles._buffer[7] = saved;
  t.seed_vertex = t.vertex_count + 3;
  expect_topology_rejected(RejectReason::kIndexOutOfRange);
  t.seed_vertex = s_->patch->topology.seed_vertex;

  const double u = t.uv_scs._buffer[4];
  t.uv_scs._buffer[4] = kNaN;
  expect_topology_rejected(RejectReason::kNonFinite);
  t.uv_scs._buffer[4] = 1e6;
  expect_topology_rejected(RejectReason::kValueOutOfRange);
  t.uv_scs._buffer[4] = u;

  // Triangle 0 collapsed: all its corners at the same SCS point.
  const auto* tri = t.triangles._buffer;
  const double u0 = t.uv_scs._buffer[2 * tri[0]];
  const double v0 = t.uv_scs._buffer[2 * tri[0] + 1];
  const double saved_uv[4] = {t.uv_scs._buffer[2 * tri[1]], t.uv_scs._buffer[2 * tri[1] + 1],
                              t.uv_scs._buffer[2 * tri[2]], t.uv_scs._buffer[2 * tri[2] + 1]};
  for (int k = 1; k < 3; ++k) {
    t.uv_scs._buffer[2 * tri[k]] = u0;
    t.uv_scs._buffer[2 * tri[k] + 1] = v0;
  }
  expect_topology_rejected(RejectReason::kDegenerate);
  t.uv_scs._buffer[2 * tri[1]] = saved_uv[0];
  t.uv_scs._buffer[2 * tri[1] + 1] = saved_uv[1];
  t.uv_scs._buffer[2 * tri[2]] = saved_uv[2];
  t.uv_scs._buffer[2 * tri[2] + 1] = saved_uv[3];

  const std::uint16_t c1 = t.triangles._buffer[1];
  t.triangles._buffer[1] = t.triangles._buffer[0];  // a triangle using a vertex twice
  expect_topology_rejected(RejectReason::kMesh);
  t.triangles._buffer[1] = c1;

  EXPECT_FALSE(v_.has_topology());
  EXPECT_EQ(total(v_), 11U);
  // Restored, it passes.
  EXPECT_FALSE(v_.check_topology(t).has_value());
}

TEST_F(SampleValidation, RejectsEachKindOfBadSnapshot) {
  ASSERT_FALSE(v_.check_topology(s_->topology.get()).has_value());
  auto& m = s_->snap.get();

  m.protocol_version = 2;
  expect_snapshot_rejected(RejectReason::kVersion);
  m.protocol_version = proto::kProtocolVersion;

  m.session_id = 78;
  expect_snapshot_rejected(RejectReason::kSession);
  m.session_id = 77;

  m.vertex_count -= 1;
  expect_snapshot_rejected(RejectReason::kSize);
  m.vertex_count += 1;
  m.vertices._length -= 14;
  expect_snapshot_rejected(RejectReason::kSize);
  m.vertices._length += 14;

  m.publish_time_ns = m.capture_time_ns - 1;  // published before it was captured
  expect_snapshot_rejected(RejectReason::kTimestamp);
  m.publish_time_ns = m.capture_time_ns + 5'000'000'000;  // 5 s in the pipeline
  expect_snapshot_rejected(RejectReason::kTimestamp);
  m.publish_time_ns = m.capture_time_ns + 10'000'000;

  m.position_scale_m[1] = kNaN;
  expect_snapshot_rejected(RejectReason::kNonFinite);
  m.position_scale_m[1] = 0.0;
  expect_snapshot_rejected(RejectReason::kQuantization);
  m.position_scale_m[1] = s_->snapshot->header.position_scale_m[1];
  m.visible_fraction = 1.5F;
  expect_snapshot_rejected(RejectReason::kQuantization);
  m.visible_fraction = 0.9F;

  // Triangle 0 collapsed in physical space (and DCS): its corners get vertex 0's codes.
  const auto& tri = s_->patch->topology.triangles[0];
  std::uint8_t saved[3][14];
  for (std::size_t k = 0; k < 3; ++k)
    std::memcpy(saved[k], m.vertices._buffer + 14 * static_cast<std::size_t>(tri[k]), 14);
  for (std::size_t k = 1; k < 3; ++k)
    std::memcpy(m.vertices._buffer + 14 * static_cast<std::size_t>(tri[k]), saved[0], 14);
  expect_snapshot_rejected(RejectReason::kDegenerate);
  for (std::size_t k = 0; k < 3; ++k)
    std::memcpy(m.vertices._buffer + 14 * static_cast<std::size_t>(tri[k]), saved[k], 14);

  EXPECT_FALSE(v_.check_snapshot(m, 1'020'000'000).has_value());
  EXPECT_EQ(v_.snapshot().header.sequence, 1U);
  // The same sequence again, then an older one.
  expect_snapshot_rejected(RejectReason::kSequenceBackwards);
  test::set_snapshot(*s_, 0, 900'000'000);
  expect_snapshot_rejected(RejectReason::kSequenceBackwards);
  // A newer sequence but an older capture time.
  test::set_snapshot(*s_, 5, 500'000'000);
  expect_snapshot_rejected(RejectReason::kTimestamp);
  EXPECT_EQ(v_.snapshot().header.sequence, 1U) << "the last accepted snapshot stays in effect";
  EXPECT_EQ(total(v_), 13U);
  EXPECT_EQ(v_.accepted_snapshots(), 1U);
}

TEST_F(SampleValidation, ChecksPublishTimeAgainstTheLocalClockWhenShared) {
  ValidationConfig c;
  c.max_clock_offset_ns = 100'000'000;
  SampleValidator v(c);
  ASSERT_FALSE(v.check_topology(s_->topology.get()).has_value());
  // Published at 1.010 s; received 3 s later on a shared clock: implausible.
  EXPECT_EQ(v.check_snapshot(s_->snap.get(), 4'010'000'000), RejectReason::kTimestamp);
  EXPECT_FALSE(v.check_snapshot(s_->snap.get(), 1'050'000'000).has_value());
}

TEST_F(SampleValidation, NewSessionResetsTheSequence) {
  ASSERT_FALSE(v_.check_topology(s_->topology.get()).has_value());
  test::set_snapshot(*s_, 100, 2'000'000'000);
  ASSERT_FALSE(v_.check_snapshot(s_->snap.get(), 0).has_value());
  // A new host session: its topology, then its snapshots from sequence 1 and an earlier clock.
  auto fresh = make_link_samples(99, 1, 1'000'000'000);
  ASSERT_FALSE(v_.check_topology(fresh->topology.get()).has_value());
  EXPECT_EQ(v_.topology().session_id, 99U);
  EXPECT_EQ(v_.check_snapshot(s_->snap.get(), 0), RejectReason::kSession)
      << "a snapshot of the old session";
  EXPECT_FALSE(v_.check_snapshot(fresh->snap.get(), 0).has_value());
  EXPECT_EQ(v_.accepted_topologies(), 2U);
}

TEST_F(SampleValidation, RejectsEachKindOfBadTask) {
  auto& t = s_->task.get();
  auto& g = t.segments._buffer[0];
  t.protocol_version = 0;
  expect_task_rejected(RejectReason::kVersion);
  t.protocol_version = proto::kProtocolVersion;
  t.task_id = 0;
  expect_task_rejected(RejectReason::kBadTaskParameter);
  t.task_id = 42;
  t.space = 7;
  expect_task_rejected(RejectReason::kBadTaskParameter);
  t.space = 1;
  t.segments._length = 0;
  expect_task_rejected(RejectReason::kBadPath);
  t.segments._length = 1;
  g.kind = 9;
  expect_task_rejected(RejectReason::kBadPath);
  g.kind = 1;
  g.duration_s = 0.0;
  expect_task_rejected(RejectReason::kBadPath);
  g.duration_s = 0.1;  // 12.6 cm/s > the task's 5 cm/s
  expect_task_rejected(RejectReason::kBadPath);
  g.duration_s = 2 * M_PI;
  g.radius_m = kNaN;
  expect_task_rejected(RejectReason::kNonFinite);
  g.radius_m = 0.02;
  g.offset1_m = 3.0;
  expect_task_rejected(RejectReason::kValueOutOfRange);
  g.offset1_m = 0.0;
  t.offset_min_m = 0.2;  // min > max
  expect_task_rejected(RejectReason::kBadTaskParameter);
  t.offset_min_m = -0.1;
  t.k_translation_n_per_m[2] = -1.0;
  expect_task_rejected(RejectReason::kBadTaskParameter);
  t.k_translation_n_per_m[2] = kNaN;
  expect_task_rejected(RejectReason::kNonFinite);
  t.k_translation_n_per_m[2] = 500.0;
  t.max_contact_force_n = 0.0;
  expect_task_rejected(RejectReason::kBadTaskParameter);
  t.max_contact_force_n = 20.0;
  EXPECT_EQ(total(v_), 13U);
  EXPECT_FALSE(v_.check_task(t).has_value());
}

TEST(SampleValidationAuth, RequiresValidFreshTagsWhenKeyed) {
  auto s = make_link_samples(5);
  ValidationConfig c;
  c.key = test_key(1);
  SampleValidator v(c);
  auth::HmacSha256 mac(*c.key);
  auth::HmacSha256 wrong(test_key(2));

  EXPECT_EQ(v.check_topology(s->topology.get()), RejectReason::kUnauthenticated);
  dds::sign(wrong, s->topology.get(), 10);
  EXPECT_EQ(v.check_topology(s->topology.get()), RejectReason::kBadTag);
  dds::sign(mac, s->topology.get(), 10);
  EXPECT_FALSE(v.check_topology(s->topology.get()).has_value());
  EXPECT_EQ(v.check_topology(s->topology.get()), RejectReason::kReplay) << "the same message again";
  dds::sign(mac, s->topology.get(), 11);
  s->topology->uv_scs._buffer[3] += 1e-4;  // tampered after signing
  EXPECT_EQ(v.check_topology(s->topology.get()), RejectReason::kBadTag);
  s->topology->uv_scs._buffer[3] -= 1e-4;
  EXPECT_FALSE(v.check_topology(s->topology.get()).has_value());

  EXPECT_EQ(v.check_snapshot(s->snap.get(), 0), RejectReason::kUnauthenticated);
  dds::sign(wrong, s->snap.get());
  EXPECT_EQ(v.check_snapshot(s->snap.get(), 0), RejectReason::kBadTag);
  dds::sign(mac, s->snap.get());
  EXPECT_FALSE(v.check_snapshot(s->snap.get(), 0).has_value());
  EXPECT_EQ(v.check_snapshot(s->snap.get(), 0), RejectReason::kSequenceBackwards);
  s->snap->auth.counter = 7;  // counter not the sequence number
  EXPECT_EQ(v.check_snapshot(s->snap.get(), 0), RejectReason::kBadTag);

  EXPECT_EQ(v.check_task(s->task.get()), RejectReason::kUnauthenticated);
  dds::sign(mac, s->task.get(), 20);
  EXPECT_FALSE(v.check_task(s->task.get()).has_value());
  EXPECT_EQ(v.check_task(s->task.get()), RejectReason::kReplay);
  dds::sign(mac, s->task.get(), 19);  // validly signed but older than the accepted one
  EXPECT_EQ(v.check_task(s->task.get()), RejectReason::kReplay);

  EXPECT_EQ(v.rejected(RejectReason::kUnauthenticated), 3U);
  EXPECT_EQ(v.rejected(RejectReason::kBadTag), 4U);
  EXPECT_EQ(v.rejected(RejectReason::kReplay), 3U);
  EXPECT_EQ(v.accepted_topologies(), 2U);
  EXPECT_EQ(v.accepted_tasks(), 1U);
}

TEST(SampleValidationReasons, EveryReasonHasANameAndASlotInTheStatus) {
  for (std::size_t i = 0; i < kRejectReasonCount; ++i) {
    EXPECT_NE(to_string(static_cast<RejectReason>(i)), "unknown") << i;
  }
  EXPECT_LE(kRejectReasonCount, sizeof(proto::dds::ControllerStatus::rejected) / 8);
}

}  // namespace
}  // namespace imp::link
