// The simulated camera over DDS: a frame survives the round trip through the sample, every
// malformed sample is rejected with a reason, and a frame goes through the loopback
// configuration from CameraPublisher to DdsFrameSource.
#include "host/camera/dds_camera.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "shared/dds/convert.hpp"
#include "shared/dds/sample.hpp"

namespace imp::host {
namespace {

RgbdFrame make_frame(int w, int h) {
  RgbdFrame f;
  f.sequence = 7;
  f.capture_time_ns = 1'000'000;
  f.camera.intrinsics = PinholeIntrinsics{w, h, 600.0, 601.0, 0.5 * w, 0.5 * h};
  f.camera.depth_unit_m = 0.001;
  f.camera.T_base_camera = Eigen::Translation3d(0.1, 0.2, 0.3) *
                           Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized());
  f.depth.resize(static_cast<std::size_t>(w * h));
  f.bgr.resize(static_cast<std::size_t>(3 * w * h));
  for (std::size_t i = 0; i < f.depth.size(); ++i) f.depth[i] = static_cast<std::uint16_t>(i * 3);
  for (std::size_t i = 0; i < f.bgr.size(); ++i) f.bgr[i] = static_cast<std::uint8_t>(i * 5);
  return f;
}

class DdsCameraSample : public ::testing::Test {
 protected:
  dds::OwnedSample<proto::dds::CameraFrame> sample{imp_msg_dds__CameraFrame__desc};
  RgbdFrame out;
};

TEST_F(DdsCameraSample, RoundTripKeepsEverything) {
  const RgbdFrame in = make_frame(64, 48);
  ASSERT_EQ(to_sample(in, 123'456'789, sample.get()), "");
  ASSERT_EQ(from_sample(sample.get(), out), "");
  EXPECT_EQ(out.sequence, 7u);
  EXPECT_EQ(out.capture_time_ns, 123'456'789);
  EXPECT_EQ(out.width(), 64);
  EXPECT_EQ(out.camera.intrinsics.fy, 601.0);
  EXPECT_TRUE(out.camera.T_base_camera.isApprox(in.camera.T_base_camera, 1e-12));
  EXPECT_EQ(out.depth, in.depth);
  EXPECT_EQ(out.bgr, in.bgr);
}

TEST_F(DdsCameraSample, MalformedSamplesAreRejectedWithAReason) {
  ASSERT_EQ(to_sample(make_frame(16, 12), 5, sample.get()), "");
  auto expect_rejected = [&](auto&& spoil, const char* what) {
    ASSERT_EQ(to_sample(make_frame(16, 12), 5, sample.get()), "");
    spoil(sample.get());
    const std::string why = from_sample(sample.get(), out);
    EXPECT_NE(why.find(what), std::string::npos) << "got: '" << why << "'";
  };
  using F = proto::dds::CameraFrame;
  expect_rejected([](F& s) { s.protocol_version = 99; }, "protocol version");
  expect_rejected([](F& s) { s.width = 641; }, "outside");
  expect_rejected([](F& s) { s.height = 0; }, "outside");
  expect_rejected([](F& s) { s.width = 15; }, "lengths");
  expect_rejected([](F& s) { s.bgr._length -= 1; }, "lengths");
  expect_rejected([](F& s) { s.fx = std::nan(""); }, "non-finite");
  expect_rejected([](F& s) { s.fy = -1.0; }, "positive");
  expect_rejected([](F& s) { s.depth_unit_m = 0.0; }, "positive");
  expect_rejected([](F& s) { s.capture_time_ns = 0; }, "capture time");
  expect_rejected([](F& s) { s.T_base_camera[0] = 2.0; }, "rigid");
  expect_rejected([](F& s) { s.T_base_camera[15] = 0.5; }, "rigid");
  expect_rejected([](F& s) { s.T_base_camera[3] = std::numeric_limits<double>::infinity(); },
                  "non-finite");
}

TEST_F(DdsCameraSample, FramesLargerThanTheIdlBoundsAreNotSent) {
  EXPECT_NE(to_sample(make_frame(641, 2), 5, sample.get()), "");
  RgbdFrame bad = make_frame(8, 8);
  bad.bgr.pop_back();
  EXPECT_NE(to_sample(bad, 5, sample.get()), "");
}

TEST(DdsCamera, AFrameGoesFromPublisherToSourceOverLoopback) {
  CameraPublisher publisher;
  DdsFrameSourceOptions o;
  o.first_frame_timeout_s = 0.3;
  DdsFrameSource source(o);
  RgbdFrame in = make_frame(320, 240), got;
  // Best effort: discovery first, then a few tries (a fragment may be lost).
  for (int i = 0; i < 50 && publisher.matched_readers() < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  bool received = false;
  for (std::uint64_t seq = 1; seq <= 10 && !received; ++seq) {
    in.sequence = seq;
    ASSERT_TRUE(publisher.publish(in, 1'000 + static_cast<std::int64_t>(seq))) << publisher.last_error();
    try {
      received = source.next(got) == FrameStatus::kFrame;
    } catch (const std::runtime_error&) {
      received = false;  // not within the first-frame timeout: send again
    }
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(got.depth, in.depth);
  EXPECT_EQ(got.bgr, in.bgr);
  EXPECT_EQ(got.capture_time_ns, 1'000 + static_cast<std::int64_t>(got.sequence));
  EXPECT_EQ(source.counters().received, 1u);
  EXPECT_EQ(source.counters().rejected, 0u);
}

}  // namespace
}  // namespace imp::host
