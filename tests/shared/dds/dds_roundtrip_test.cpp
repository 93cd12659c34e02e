// Round trip of every imp message type through Cyclone DDS with the loopback configuration
// (CYCLONEDDS_URI, set by imp_test), the QoS of each topic (transient-local late joiners,
// latest-value snapshots), reader buffer reuse, and the snapshot's wire size per vertex.
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>

#include "shared/dds/convert.hpp"
#include "shared/dds/entity.hpp"
#include "shared/dds/sample.hpp"
#include "tests/target/dds/link_samples.hpp"

namespace imp::dds {
namespace {

using namespace proto::dds;
constexpr std::int64_t kWaitNs = 5'000'000'000;

// Takes into the reader's sample, waiting up to 5 s.
template <class T>
bool take_within(Reader<T>& r, std::int64_t timeout_ns = kWaitNs) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
  while (std::chrono::steady_clock::now() < end) {
    if (r.take() == 1) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

class DdsRoundTrip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    ASSERT_NE(uri, nullptr) << "imp_test sets CYCLONEDDS_URI to the loopback configuration";
    ASSERT_NE(std::string(uri).find("cyclonedds-loopback.xml"), std::string::npos) << uri;
  }
  Participant pub_;
  Participant sub_;
};

TEST(DdsConfig, LoopbackConfigurationIsAcceptedAndAMalformedOneIsRefused) {
  EXPECT_NO_THROW({ Participant p; });
  // A configuration with an unknown element: Cyclone refuses to create the domain.
  const char* saved = std::getenv("CYCLONEDDS_URI");
  const bool had = saved != nullptr;
  const std::string keep = had ? saved : "";
  const std::string path = "/tmp/imp_dds_bad_config_" + std::to_string(getpid()) + ".xml";
  std::ofstream(path)
      << "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\">"
         "<General><NoSuchElement>1</NoSuchElement></General></Domain></CycloneDDS>";
  setenv("CYCLONEDDS_URI", ("file://" + path).c_str(), 1);
  EXPECT_THROW({ Participant p(17); }, DdsError);
  if (had) {
    setenv("CYCLONEDDS_URI", keep.c_str(), 1);
  } else {
    unsetenv("CYCLONEDDS_URI");
  }
  std::remove(path.c_str());
}

// The shipped deployment configurations are valid Cyclone XML: with their interface and peer
// swapped for lo/127.0.0.1 (the only ones that exist here) a participant starts on them.
TEST(DdsConfig, DeploymentConfigurationsAreAccepted) {
  const char* src = std::getenv("IMP_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const char* saved = std::getenv("CYCLONEDDS_URI");
  const std::string keep = saved != nullptr ? saved : "";
  dds_domainid_t domain = 20;
  for (const char* name : {"cyclonedds-board.xml", "cyclonedds-pc.xml"}) {
    std::ifstream in(std::string(src) + "/protocol/dds/" + name);
    ASSERT_TRUE(in.good()) << name;
    std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (auto c = xml.find("<!--"); c != std::string::npos; c = xml.find("<!--")) {
      xml.erase(c, xml.find("-->", c) + 3 - c);  // comments name the addresses too
    }
    for (const char* iface : {"\"eth0\"", "\"enp3s0\""}) {
      const auto at = xml.find(iface);
      if (at != std::string::npos) xml.replace(at, std::strlen(iface), "\"lo\"");
    }
    for (const char* peer : {"192.168.50.1", "192.168.50.2"}) {
      const auto at = xml.find(peer);
      if (at != std::string::npos) xml.replace(at, std::strlen(peer), "127.0.0.1");
    }
    ASSERT_NE(xml.find("\"lo\""), std::string::npos) << name;
    ASSERT_EQ(xml.find("192.168."), std::string::npos) << name;
    const std::string path = "/tmp/imp_dds_" + std::to_string(getpid()) + "_" + name;
    std::ofstream(path) << xml;
    setenv("CYCLONEDDS_URI", ("file://" + path).c_str(), 1);
    EXPECT_NO_THROW({ Participant p(domain++); }) << name;
    std::remove(path.c_str());
  }
  if (saved != nullptr) {
    setenv("CYCLONEDDS_URI", keep.c_str(), 1);
  } else {
    unsetenv("CYCLONEDDS_URI");
  }
}

TEST_F(DdsRoundTrip, TopologyReachesALateJoiningReader) {
  auto s = test::make_link_samples(1234);
  Topic tw(pub_, imp_msg_dds__MeshTopology__desc, kTopologyTopic, TopicKind::kTopology);
  Writer<MeshTopology> w(pub_, tw);
  ASSERT_EQ(w.write(s->topology.get()), DDS_RETCODE_OK);
  // The reader is created after the write: transient-local delivers the last topology.
  Topic tr(sub_, imp_msg_dds__MeshTopology__desc, kTopologyTopic, TopicKind::kTopology);
  Reader<MeshTopology> r(sub_, tr);
  ASSERT_TRUE(take_within(r));
  const MeshTopology& got = r.sample();
  EXPECT_EQ(got.session_id, 1234U);
  EXPECT_EQ(got.vertex_count, s->topology->vertex_count);
  ASSERT_EQ(got.triangles._length, s->topology->triangles._length);
  EXPECT_EQ(
      std::memcmp(got.triangles._buffer, s->topology->triangles._buffer, got.triangles._length * 2),
      0);
  ASSERT_EQ(got.uv_scs._length, s->topology->uv_scs._length);
  EXPECT_EQ(std::memcmp(got.uv_scs._buffer, s->topology->uv_scs._buffer, got.uv_scs._length * 8),
            0);
  EXPECT_EQ(got.principal_tangent_scs._length, s->topology->principal_tangent_scs._length);
}

TEST_F(DdsRoundTrip, SnapshotIsLatestValueAndReusesTheReadersBuffer) {
  auto s = test::make_link_samples(9);
  Topic tw(pub_, imp_msg_dds__MeshSnapshot__desc, kSnapshotTopic, TopicKind::kSnapshot);
  Topic tr(sub_, imp_msg_dds__MeshSnapshot__desc, kSnapshotTopic, TopicKind::kSnapshot);
  Writer<MeshSnapshot> w(pub_, tw);
  Reader<MeshSnapshot> r(sub_, tr);
  reserve_all(r.sample());
  const std::uint8_t* buffer = r.sample().vertices._buffer;
  ASSERT_TRUE(w.wait_for_readers(1, kWaitNs));
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    s->snap->sequence_number = seq;
    ASSERT_EQ(w.write(s->snap.get()), DDS_RETCODE_OK);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(take_within(r));
  EXPECT_EQ(r.sample().sequence_number, 5U) << "KEEP_LAST 1: only the newest is kept";
  EXPECT_EQ(r.take(), 0);
  const MeshSnapshot& got = r.sample();
  EXPECT_EQ(got.vertex_count, s->snap->vertex_count);
  ASSERT_EQ(got.vertices._length, s->snap->vertices._length);
  EXPECT_EQ(std::memcmp(got.vertices._buffer, s->snap->vertices._buffer, got.vertices._length), 0);
  EXPECT_EQ(got.position_scale_m[2], s->snap->position_scale_m[2]);
  EXPECT_EQ(got.visible_fraction, s->snap->visible_fraction);
  EXPECT_EQ(got.vertices._buffer, buffer) << "deserialised into the reserved buffer";
  s->snap->sequence_number = 6;
  ASSERT_EQ(w.write(s->snap.get()), DDS_RETCODE_OK);
  ASSERT_TRUE(take_within(r));
  EXPECT_EQ(r.sample().vertices._buffer, buffer) << "no reallocation on the next take";
}

// Serialised size of one snapshot of `nv` vertices (through a reader's dds_takecdr).
std::uint32_t serialized_snapshot_bytes(const Participant& pub, const Participant& sub,
                                        const MeshSnapshot& sample) {
  Topic tw(pub, imp_msg_dds__MeshSnapshot__desc, kSnapshotTopic, TopicKind::kSnapshot);
  Topic tr(sub, imp_msg_dds__MeshSnapshot__desc, kSnapshotTopic, TopicKind::kSnapshot);
  Writer<MeshSnapshot> w(pub, tw);
  Qos qos = make_qos(TopicKind::kSnapshot);
  Entity raw(dds_create_reader(sub.handle(), tr.handle(), qos.get(), nullptr));
  EXPECT_TRUE(raw.valid());
  EXPECT_TRUE(w.wait_for_readers(1, kWaitNs));
  EXPECT_EQ(w.write(sample), DDS_RETCODE_OK);
  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info{};
  dds_return_t n = 0;
  for (int i = 0; i < 500 && n <= 0; ++i) {
    n = dds_takecdr(raw.handle(), &sd, 1, &info, DDS_ANY_STATE);
    if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(n, 1);
  if (n != 1) return 0;
  const std::uint32_t bytes = ddsi_serdata_size(sd);
  ddsi_serdata_unref(sd);
  return bytes;
}

TEST_F(DdsRoundTrip, SnapshotWireSizeIsAbout14BytesPerVertex) {
  auto small = test::make_link_samples(9);
  // The largest patch the capacities allow: a 63 × 63-cell grid has 64 × 64 = 4096 vertices.
  auto big = std::make_unique<test::LinkSamples>();
  big->patch = test::make_grid_patch(63, 63, 0.1, 0.2, 3);
  big->patch->topology.session_id = 9;
  big->snapshot = std::make_unique<proto::snapshot::Snapshot>();
  test::set_snapshot(*big, 1, 1'000'000'000);
  ASSERT_EQ(big->snap->vertex_count, proto::kMaxPatchVertices);
  for (const test::LinkSamples* s : {small.get(), big.get()}) {
    const std::uint32_t bytes = serialized_snapshot_bytes(pub_, sub_, s->snap.get());
    const std::uint32_t nv = s->snap->vertex_count;
    std::printf(
        "snapshot: %u vertices, %u bytes serialised = 14 B/vertex + %u B header/auth "
        "(%.2f B/vertex)\n",
        nv, bytes, bytes - 14 * nv, static_cast<double>(bytes) / nv);
    EXPECT_GE(bytes, 14 * nv);
    EXPECT_LE(bytes, 14 * nv + 256) << "header + auth stay under 256 bytes";
    if (nv == proto::kMaxPatchVertices) {
      EXPECT_LE(static_cast<double>(bytes) / nv, 14.1);
    }
  }
}

TEST_F(DdsRoundTrip, TaskStatusAndCameraFrameRoundTrip) {
  auto s = test::make_link_samples(3);
  Topic tt_w(pub_, imp_msg_dds__Task__desc, kTaskTopic, TopicKind::kTask);
  Topic tt_r(sub_, imp_msg_dds__Task__desc, kTaskTopic, TopicKind::kTask);
  Topic ts_w(pub_, imp_msg_dds__ControllerStatus__desc, kStatusTopic, TopicKind::kStatus);
  Topic ts_r(sub_, imp_msg_dds__ControllerStatus__desc, kStatusTopic, TopicKind::kStatus);
  Topic tc_w(pub_, imp_msg_dds__CameraFrame__desc, kCameraTopic, TopicKind::kCamera);
  Topic tc_r(sub_, imp_msg_dds__CameraFrame__desc, kCameraTopic, TopicKind::kCamera);
  Writer<Task> task_w(pub_, tt_w);
  Reader<Task> task_r(sub_, tt_r);
  Writer<ControllerStatus> status_w(pub_, ts_w);
  Reader<ControllerStatus> status_r(sub_, ts_r);
  Writer<CameraFrame> camera_w(pub_, tc_w);
  Reader<CameraFrame> camera_r(sub_, tc_r);
  ASSERT_TRUE(task_w.wait_for_readers(1, kWaitNs));
  ASSERT_TRUE(status_w.wait_for_readers(1, kWaitNs));
  ASSERT_TRUE(camera_w.wait_for_readers(1, kWaitNs));

  ASSERT_EQ(task_w.write(s->task.get()), DDS_RETCODE_OK);
  ASSERT_TRUE(take_within(task_r));
  EXPECT_EQ(task_r.sample().task_id, 42U);
  ASSERT_EQ(task_r.sample().segments._length, 1U);
  EXPECT_EQ(task_r.sample().segments._buffer[0].radius_m, 0.02);
  EXPECT_EQ(task_r.sample().max_speed_m_per_s, 0.05);

  ControllerStatus st{};
  st.protocol_version = proto::kProtocolVersion;
  st.mode = 2;
  st.tick = 12345;
  st.torque_nm[7] = -1.5;
  st.rejected[16] = 99;
  ASSERT_EQ(status_w.write(st), DDS_RETCODE_OK);
  ASSERT_TRUE(take_within(status_r));
  EXPECT_EQ(status_r.sample().tick, 12345U);
  EXPECT_EQ(status_r.sample().torque_nm[7], -1.5);
  EXPECT_EQ(status_r.sample().rejected[16], 99U);

  OwnedSample<CameraFrame> frame(imp_msg_dds__CameraFrame__desc);
  reserve_all(frame.get());
  frame->width = 640;
  frame->height = 480;
  frame->fx = 615.0;
  frame->depth._length = 640 * 480;
  frame->bgr._length = 640 * 480 * 3;
  for (std::uint32_t i = 0; i < frame->depth._length; ++i) {
    frame->depth._buffer[i] = static_cast<std::uint16_t>(i * 7);
  }
  for (std::uint32_t i = 0; i < frame->bgr._length; ++i) {
    frame->bgr._buffer[i] = static_cast<std::uint8_t>(i * 13);
  }
  reserve_all(camera_r.sample());
  // Best effort over loopback: a 1.5 MB frame may lose a fragment; retry a few times.
  bool got = false;
  for (std::uint64_t seq = 1; seq <= 10 && !got; ++seq) {
    frame->sequence_number = seq;
    ASSERT_EQ(camera_w.write(frame.get()), DDS_RETCODE_OK);
    got = take_within(camera_r, 500'000'000);
  }
  ASSERT_TRUE(got);
  const CameraFrame& c = camera_r.sample();
  EXPECT_EQ(c.width, 640U);
  ASSERT_EQ(c.depth._length, 640U * 480U);
  ASSERT_EQ(c.bgr._length, 640U * 480U * 3U);
  EXPECT_EQ(std::memcmp(c.depth._buffer, frame->depth._buffer, c.depth._length * 2), 0);
  EXPECT_EQ(std::memcmp(c.bgr._buffer, frame->bgr._buffer, c.bgr._length), 0);
}

TEST_F(DdsRoundTrip, OversizedSequenceIsRefusedByTheWriter) {
  auto s = test::make_link_samples(9);
  Topic tw(pub_, imp_msg_dds__MeshSnapshot__desc, kSnapshotTopic, TopicKind::kSnapshot);
  Writer<MeshSnapshot> w(pub_, tw);
  // Beyond the IDL bound: the serialiser refuses it rather than sending it.
  OwnedSample<MeshSnapshot> big(imp_msg_dds__MeshSnapshot__desc);
  big.get() = MeshSnapshot{};
  reserve(big->vertices, static_cast<std::uint32_t>(kMaxSnapshotVertexBytes + 14));
  big->vertices._length = static_cast<std::uint32_t>(kMaxSnapshotVertexBytes + 14);
  EXPECT_NE(w.write(big.get()), DDS_RETCODE_OK);
}

}  // namespace
}  // namespace imp::dds
