// Where RGB-D frames come from: the interface every camera source implements, and an in-memory
// fake for tests.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "host/camera/rgbd_frame.hpp"

namespace imp::host {

enum class FrameStatus {
  kFrame,  ///< `frame` holds the next frame
  kEnd,    ///< the source has no more frames (end of a recording); further calls return kEnd
  kError,  ///< no frame this time, but the source may deliver again (a live camera's timeout);
           ///< error() says why
};

/// A source of RGB-D frames. next() overwrites the caller's frame, reusing its buffers (a frame
/// passed in again and again stops allocating once it has the image size). Sources that cannot go
/// on (a corrupt recording, a lost device) throw; kError is for transient failures.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;

  [[nodiscard]] virtual FrameStatus next(RgbdFrame& frame) = 0;
  /// Why the last next() returned kError (empty otherwise).
  [[nodiscard]] virtual std::string error() const { return {}; }
};

/// Plays back frames held in memory, in order (a fake camera for tests and dry runs).
class MemoryFrameSource final : public FrameSource {
 public:
  explicit MemoryFrameSource(std::vector<RgbdFrame> frames) : frames_(std::move(frames)) {}

  [[nodiscard]] FrameStatus next(RgbdFrame& frame) override {
    if (next_ >= frames_.size()) return FrameStatus::kEnd;
    frame = frames_[next_++];
    return FrameStatus::kFrame;
  }
  void rewind() { next_ = 0; }
  [[nodiscard]] std::size_t size() const { return frames_.size(); }

 private:
  std::vector<RgbdFrame> frames_;
  std::size_t next_ = 0;
};

}  // namespace imp::host
