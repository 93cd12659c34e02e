// TargetLink wired to a real control::Controller (on the fake CAN bus of the control tests):
// topology and snapshots published over DDS reach the controller, which goes to TRACKING; the
// host sees the controller's mode, session and ticks in ControllerStatus; a bad snapshot is
// counted and the controller keeps tracking.
#include "target/dds/controller_hooks.hpp"

#include <gtest/gtest.h>

#include "host/publish/host_publisher.hpp"
#include "shared/snapshot/snapshot_codec.hpp"
#include "tests/target/control/controller_harness.hpp"
#include "tests/target/dds/link_processes.hpp"

namespace imp::link {
namespace {

TEST(ControllerHooks, PublishedPatchDrivesTheControllerToTrackingAndStatusReportsIt) {
  test::ControllerHarness h;
  TargetLink link(LinkConfig{}, make_controller_hooks(*h.controller));
  host::HostPublisher pub(host::PublisherConfig{});
  ASSERT_TRUE(pub.wait_for_target(10'000'000'000));
  link.start();
  h.controller->start(h.now_ns);
  ASSERT_TRUE(pub.publish_topology(h.patch->topology));

  auto snap = std::make_unique<proto::snapshot::Snapshot>();
  std::uint64_t seq = 0;
  const auto publish_now = [&] {
    snapshot::SnapshotInfo info;
    info.session_id = h.patch->topology.session_id;
    info.sequence = ++seq;
    info.capture_time_ns = h.now_ns;
    info.publish_time_ns = h.now_ns + 1'000'000;
    ASSERT_EQ(snapshot::encode(h.patch->state, info, *snap), snapshot::CodecStatus::kOk);
    ASSERT_TRUE(pub.publish_snapshot(*snap));
  };
  // 30 Hz snapshots against 200 Hz ticks of the virtual clock, paced at about real time.
  bool tracking = false;
  for (int frame = 0; frame < 300 && !tracking; ++frame) {
    publish_now();
    for (int k = 0; k < 6; ++k)
      tracking = h.tick() == control::Mode::kTracking || tracking;
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  ASSERT_TRUE(tracking) << "mode " << control::to_string(h.controller->mode())
                        << ", accepted snapshots " << link.counters().accepted_snapshots
                        << ", refused " << link.counters().refused;
  for (int frame = 0; frame < 30; ++frame) {
    publish_now();
    for (int k = 0; k < 6; ++k)
      EXPECT_EQ(h.tick(), control::Mode::kTracking);
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  // A malformed snapshot: counted by the link, never offered; tracking continues.
  auto bad = std::make_unique<proto::snapshot::Snapshot>(*snap);
  bad->header.sequence = ++seq;
  bad->header.session_id = 999;
  ASSERT_TRUE(pub.publish_snapshot(*bad));
  ASSERT_TRUE(test::eventually(
      [&] {
        return link.counters().rejected[static_cast<std::size_t>(RejectReason::kSession)] == 1;
      },
      5.0));
  publish_now();
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(h.tick(), control::Mode::kTracking);

  proto::dds::ControllerStatus st{};
  ASSERT_TRUE(test::eventually(
      [&] {
        return pub.take_status(st) &&
               st.mode == static_cast<std::uint8_t>(control::Mode::kTracking) && st.tick > 100 &&
               st.accepted_snapshots > 30 &&
               st.rejected[static_cast<std::size_t>(RejectReason::kSession)] == 1;
      },
      5.0))
      << "last status: mode " << int(st.mode) << ", tick " << st.tick << ", snapshots "
      << st.accepted_snapshots;
  EXPECT_EQ(st.session_id, h.patch->topology.session_id);
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(RejectReason::kSession)], 1U);
  EXPECT_GE(st.active_triangle, 0);
  EXPECT_EQ(st.joint_count, h.bus_config.joint_count);
  EXPECT_EQ(link.counters().refused, 0U);
  link.stop();
}

}  // namespace
}  // namespace imp::link
