// RGB-D frames over DDS (topic rt/imp/camera/frame, best effort, KEEP_LAST 1; docs/protocol.md):
// the simulator's camera as a separate process from the host pipeline.
//
// Capture times on the wire are CLOCK_MONOTONIC nanoseconds of the publishing machine (the
// simulator and the host run on one PC), so the host's snapshots carry the true capture instant
// and imp-target's snapshot age is the capture-to-use latency.
//
// A 640×480 frame is 1.5 MB on the wire; best effort over loopback can lose a fragment and with
// it the frame: the source counts sequence gaps and carries on with the next frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/camera/frame_source.hpp"
#include "shared/rt/recent_samples.hpp"
#include "host/camera/rgbd_frame.hpp"
#include "protocol/dds/messages.hpp"

namespace imp::host {

/// Fills a CameraFrame sample; `capture_time_ns` replaces the frame's own. The sample's
/// sequences must have their capacity (dds::reserve_all) when the frame is larger than them.
/// Returns an empty string, or why the frame cannot be sent (larger than the IDL bounds).
[[nodiscard]] std::string to_sample(const RgbdFrame& frame, std::int64_t capture_time_ns,
                                    proto::dds::CameraFrame& out);

/// Validates a received sample (protocol version, size within bounds, buffer lengths matching
/// the size, finite positive intrinsics and depth unit, a rigid T_base_camera) and copies it.
/// Returns an empty string, or the reason it was rejected (`out` is then unspecified).
[[nodiscard]] std::string from_sample(const proto::dds::CameraFrame& in, RgbdFrame& out);

/// Publishes frames (the simulator's side). Configuration time: the constructor creates the
/// participant and writer and throws dds::DdsError on failure.
class CameraPublisher {
 public:
  CameraPublisher();
  ~CameraPublisher();
  CameraPublisher(const CameraPublisher&) = delete;
  CameraPublisher& operator=(const CameraPublisher&) = delete;

  /// Sends one frame stamped `capture_time_ns` (monotonic). False when it could not be sent.
  bool publish(const RgbdFrame& frame, std::int64_t capture_time_ns);
  [[nodiscard]] std::uint64_t published() const;
  [[nodiscard]] std::uint64_t failed() const;
  [[nodiscard]] const std::string& last_error() const;
  /// Readers currently matched (a host listening).
  [[nodiscard]] int matched_readers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct DdsFrameSourceOptions {
  double first_frame_timeout_s = 30.0;  ///< no first frame within this: an error (throws)
  double end_timeout_s = 3.0;           ///< no frame for this long after one: the end (kEnd)
};

/// Frames from the topic, newest first (the host processes the latest frame; frames that were
/// replaced before it got to them are counted as skipped). Invalid samples are rejected and
/// counted, never returned.
class DdsFrameSource final : public FrameSource {
 public:
  explicit DdsFrameSource(const DdsFrameSourceOptions& options = {});
  ~DdsFrameSource() override;

  /// Waits for the next valid frame. kEnd after end_timeout_s without one (the simulator has
  /// stopped); throws std::runtime_error when no first frame comes within
  /// first_frame_timeout_s.
  [[nodiscard]] FrameStatus next(RgbdFrame& frame) override;
  [[nodiscard]] std::string error() const override;

  struct Counters {
    std::uint64_t received = 0;  ///< valid frames returned
    std::uint64_t rejected = 0;  ///< invalid samples
    std::uint64_t gaps = 0;      ///< frames missing between the sequence numbers received
    std::string last_rejection;
    /// Of the last 65 536 frames returned: each one's age when taken, this machine's
    /// CLOCK_MONOTONIC minus the capture time (rendering or exposure, publishing and transport:
    /// the latency before the pipeline) …
    rt::RecentSamples taken_age_ms;
    /// … and the time from its publication (the writer's source timestamp) to the take, on
    /// CLOCK_REALTIME: the transport, when both processes share this machine's clock.
    rt::RecentSamples transport_ms;
  };
  [[nodiscard]] const Counters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::host
