// The snapshot builder: header fields from the pipeline, sequence numbering per session.
#include "host/snapshot/snapshot_builder.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <memory>

namespace imp::host {
namespace {

std::unique_ptr<geo::PatchState> small_state() {
  auto s = std::make_unique<geo::PatchState>();
  s->vertex_count = 3;
  s->position[0] = {0.26, 0.025, 0.18};
  s->position[1] = {0.27, 0.025, 0.18};
  s->position[2] = {0.26, 0.035, 0.18};
  for (int v = 0; v < 3; ++v) s->normal[static_cast<std::size_t>(v)] = {0.0, 0.0, 1.0};
  s->uv_dcs[1] = {0.01, 0.0};
  s->uv_dcs[2] = {0.0, 0.01};
  return s;
}

TEST(SnapshotBuilder, NumbersSnapshotsPerSessionAndStampsThePublishTime) {
  std::int64_t now = 1000;
  SnapshotBuilder builder(7, [&] { return now += 10; });
  auto state = small_state();
  auto snap = std::make_unique<proto::snapshot::Snapshot>();
  ASSERT_EQ(builder.build(*state, 500, {0.75, 0.0003}, *snap), snapshot::CodecStatus::kOk);
  EXPECT_EQ(snap->header.session_id, 7U);
  EXPECT_EQ(snap->header.sequence, 0U);
  EXPECT_EQ(snap->header.capture_time_ns, 500);
  EXPECT_EQ(snap->header.publish_time_ns, 1010);
  EXPECT_FLOAT_EQ(snap->header.visible_fraction, 0.75F);
  EXPECT_FLOAT_EQ(snap->header.residual_m, 0.0003F);
  ASSERT_EQ(builder.build(*state, 600, {}, *snap), snapshot::CodecStatus::kOk);
  EXPECT_EQ(snap->header.sequence, 1U);
  EXPECT_EQ(snap->header.publish_time_ns, 1020);
  // A failed build does not consume a sequence number and leaves the snapshot alone.
  state->position[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(builder.build(*state, 700, {}, *snap), snapshot::CodecStatus::kNonFinite);
  EXPECT_EQ(builder.next_sequence(), 2U);
  EXPECT_EQ(snap->header.sequence, 1U);
  EXPECT_EQ(builder.build(*small_state(), 700, {1.5, 0.0}, *snap), snapshot::CodecStatus::kBadQuality);
  ASSERT_EQ(builder.build(*small_state(), 800, {}, *snap), snapshot::CodecStatus::kOk);
  EXPECT_EQ(snap->header.sequence, 2U);
  builder.start_session(8);
  EXPECT_EQ(builder.session_id(), 8U);
  ASSERT_EQ(builder.build(*small_state(), 900, {}, *snap), snapshot::CodecStatus::kOk);
  EXPECT_EQ(snap->header.session_id, 8U);
  EXPECT_EQ(snap->header.sequence, 0U);
}

TEST(SnapshotBuilder, DefaultsToTheMonotonicClock) {
  SnapshotBuilder builder(1);
  auto snap = std::make_unique<proto::snapshot::Snapshot>();
  const std::int64_t before = monotonic_now_ns();
  ASSERT_EQ(builder.build(*small_state(), before, {}, *snap), snapshot::CodecStatus::kOk);
  EXPECT_GE(snap->header.publish_time_ns, before);
  EXPECT_LE(snap->header.publish_time_ns, monotonic_now_ns());
}

}  // namespace
}  // namespace imp::host
