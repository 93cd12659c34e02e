#include "host/camera/dds_camera.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "shared/dds/convert.hpp"
#include "shared/dds/entity.hpp"
#include "shared/dds/sample.hpp"
#include "shared/rt/clock.hpp"

namespace imp::host {

namespace dds = imp::dds;
using proto::dds::CameraFrame;

std::string to_sample(const RgbdFrame& frame, std::int64_t capture_time_ns, CameraFrame& out) {
  const auto w = static_cast<std::size_t>(frame.width());
  const auto h = static_cast<std::size_t>(frame.height());
  if (frame.width() <= 0 || frame.height() <= 0 || w > proto::dds::kMaxCameraWidth ||
      h > proto::dds::kMaxCameraHeight) {
    return "frame size " + std::to_string(frame.width()) + "x" + std::to_string(frame.height()) +
           " outside the IDL bounds";
  }
  if (frame.depth.size() != w * h || frame.bgr.size() != 3 * w * h) {
    return "frame buffers do not match its size";
  }
  dds::reserve(out.depth, static_cast<std::uint32_t>(w * h));
  dds::reserve(out.bgr, static_cast<std::uint32_t>(3 * w * h));
  out.protocol_version = proto::kProtocolVersion;
  out.sequence_number = frame.sequence;
  out.capture_time_ns = capture_time_ns;
  out.width = static_cast<std::uint32_t>(w);
  out.height = static_cast<std::uint32_t>(h);
  const PinholeIntrinsics& k = frame.camera.intrinsics;
  out.fx = k.fx;
  out.fy = k.fy;
  out.cx = k.cx;
  out.cy = k.cy;
  out.depth_unit_m = frame.camera.depth_unit_m;
  const Eigen::Matrix4d T = frame.camera.T_base_camera.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out.T_base_camera[4 * r + c] = T(r, c);
  }
  out.depth._length = static_cast<std::uint32_t>(w * h);
  std::memcpy(out.depth._buffer, frame.depth.data(), w * h * sizeof(std::uint16_t));
  out.bgr._length = static_cast<std::uint32_t>(3 * w * h);
  std::memcpy(out.bgr._buffer, frame.bgr.data(), 3 * w * h);
  return {};
}

std::string from_sample(const CameraFrame& in, RgbdFrame& out) {
  if (in.protocol_version != proto::kProtocolVersion) {
    return "protocol version " + std::to_string(in.protocol_version) + ", expected " +
           std::to_string(proto::kProtocolVersion);
  }
  if (in.width == 0 || in.height == 0 || in.width > proto::dds::kMaxCameraWidth ||
      in.height > proto::dds::kMaxCameraHeight) {
    return "size " + std::to_string(in.width) + "x" + std::to_string(in.height) +
           " outside 1..640 x 1..480";
  }
  const std::size_t pixels = static_cast<std::size_t>(in.width) * in.height;
  if (in.depth._length != pixels || in.bgr._length != 3 * pixels ||
      (pixels > 0 && (in.depth._buffer == nullptr || in.bgr._buffer == nullptr))) {
    return "depth/colour lengths do not match the size";
  }
  const double k[] = {in.fx, in.fy, in.cx, in.cy, in.depth_unit_m};
  for (double v : k) {
    if (!std::isfinite(v)) return "non-finite intrinsics or depth unit";
  }
  if (!(in.fx > 0.0) || !(in.fy > 0.0) || !(in.depth_unit_m > 0.0) || in.depth_unit_m > 1.0) {
    return "focal lengths and depth unit must be positive (depth unit at most 1 m)";
  }
  if (in.capture_time_ns <= 0) return "capture time not positive";
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = in.T_base_camera[4 * r + c];
  }
  if (!T.allFinite()) return "non-finite T_base_camera";
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0 ||
      (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    return "T_base_camera is not a rigid transform";
  }
  out.sequence = in.sequence_number;
  out.capture_time_ns = in.capture_time_ns;
  out.camera.intrinsics = PinholeIntrinsics{static_cast<int>(in.width),
                                            static_cast<int>(in.height), in.fx, in.fy, in.cx,
                                            in.cy};
  out.camera.depth_unit_m = in.depth_unit_m;
  out.camera.T_base_camera.matrix() = T;
  out.depth.assign(in.depth._buffer, in.depth._buffer + pixels);
  out.bgr.assign(in.bgr._buffer, in.bgr._buffer + 3 * pixels);
  return {};
}

// ---- publisher ---------------------------------------------------------------------------------

struct CameraPublisher::Impl {
  dds::Participant participant;
  dds::Topic topic{participant, imp_msg_dds__CameraFrame__desc, proto::dds::kCameraTopic,
                   dds::TopicKind::kCamera};
  dds::Writer<CameraFrame> writer{participant, topic};
  dds::OwnedSample<CameraFrame> sample{imp_msg_dds__CameraFrame__desc};
  std::uint64_t published = 0, failed = 0;
  std::string last_error;
};

CameraPublisher::CameraPublisher() : impl_(std::make_unique<Impl>()) {
  dds::reserve_all(impl_->sample.get());
}
CameraPublisher::~CameraPublisher() = default;

bool CameraPublisher::publish(const RgbdFrame& frame, std::int64_t capture_time_ns) {
  Impl& s = *impl_;
  std::string why = to_sample(frame, capture_time_ns, s.sample.get());
  if (why.empty()) {
    const dds_return_t rc = s.writer.write(s.sample.get());
    if (rc == DDS_RETCODE_OK) {
      ++s.published;
      return true;
    }
    why = std::string("dds_write: ") + dds_strretcode(rc);
  }
  ++s.failed;
  s.last_error = std::move(why);
  return false;
}

std::uint64_t CameraPublisher::published() const { return impl_->published; }
std::uint64_t CameraPublisher::failed() const { return impl_->failed; }
const std::string& CameraPublisher::last_error() const { return impl_->last_error; }
int CameraPublisher::matched_readers() const { return impl_->writer.matched_readers(); }

// ---- frame source ------------------------------------------------------------------------------

struct DdsFrameSource::Impl {
  DdsFrameSourceOptions options;
  dds::Participant participant;
  dds::Topic topic{participant, imp_msg_dds__CameraFrame__desc, proto::dds::kCameraTopic,
                   dds::TopicKind::kCamera};
  dds::Reader<CameraFrame> reader{participant, topic};
  dds::WaitSet waitset{participant};
  Counters counters;
  std::uint64_t last_sequence = 0;
  bool any = false;
  std::string error;
};

DdsFrameSource::DdsFrameSource(const DdsFrameSourceOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  dds::reserve_all(impl_->reader.sample());
  impl_->waitset.attach_reader(impl_->reader.handle());
}
DdsFrameSource::~DdsFrameSource() = default;

FrameStatus DdsFrameSource::next(RgbdFrame& frame) {
  Impl& s = *impl_;
  s.error.clear();
  const double timeout_s = s.any ? s.options.end_timeout_s : s.options.first_frame_timeout_s;
  const std::int64_t give_up = rt::monotonic_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  for (;;) {
    // KEEP_LAST 1: what is there is the newest frame.
    const int taken = s.reader.take();
    if (taken < 0) {
      s.error = std::string("dds take: ") + dds_strretcode(taken);
      return FrameStatus::kError;
    }
    if (taken == 1) {
      const CameraFrame& in = s.reader.sample();
      if (std::string why = from_sample(in, frame); !why.empty()) {
        ++s.counters.rejected;
        s.counters.last_rejection = why;
        continue;
      }
      if (s.any && frame.sequence > s.last_sequence + 1) {
        s.counters.gaps += frame.sequence - s.last_sequence - 1;
      }
      s.last_sequence = frame.sequence;
      s.any = true;
      ++s.counters.received;
      s.counters.taken_age_ms.add(
          1e-6 * static_cast<double>(rt::monotonic_ns() - frame.capture_time_ns));
      s.counters.transport_ms.add(
          1e-6 * static_cast<double>(dds_time() - s.reader.info().source_timestamp));
      return FrameStatus::kFrame;
    }
    const std::int64_t now = rt::monotonic_ns();
    if (now >= give_up) {
      if (s.any) return FrameStatus::kEnd;
      throw std::runtime_error("no camera frame on " + std::string(proto::dds::kCameraTopic) +
                               " within " + std::to_string(static_cast<int>(timeout_s)) +
                               " s (is imp sim running with --publish-frames?)");
    }
    (void)s.waitset.wait(std::min<std::int64_t>(give_up - now, 100'000'000));
  }
}

std::string DdsFrameSource::error() const { return impl_->error; }
const DdsFrameSource::Counters& DdsFrameSource::counters() const { return impl_->counters; }

}  // namespace imp::host
