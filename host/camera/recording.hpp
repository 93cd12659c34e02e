// Recorded RGB-D sequences on disk: a reader (a FrameSource) and a writer for the same format.
// The format is documented in docs/recordings.md:
//
//   <dir>/camera.toml          calibration (host/camera/camera_model_config.hpp layout)
//   <dir>/timestamps.txt       one line per frame: "<index> <sequence> <capture_time_ns>"
//   <dir>/color/<index>.png    8-bit 3-channel colour (index zero-padded to 6 digits)
//   <dir>/depth/<index>.png    16-bit 1-channel depth in counts of depth_unit_m (0 = no data)
//
// Host-side adapters: they allocate and throw RecordingError (naming the file and the problem)
// on anything malformed. OpenCV's imgcodecs stays inside recording.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "host/camera/frame_source.hpp"
#include "host/camera/rgbd_frame.hpp"

namespace imp::host {

/// A problem with one file of a recording.
class RecordingError : public std::runtime_error {
 public:
  RecordingError(const std::filesystem::path& file, const std::string& problem);
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

/// File names inside a recording directory.
struct RecordingLayout {
  static constexpr const char* kCalibration = "camera.toml";
  static constexpr const char* kTimestamps = "timestamps.txt";
  static constexpr const char* kColorDir = "color";
  static constexpr const char* kDepthDir = "depth";

  [[nodiscard]] static std::filesystem::path color_file(const std::filesystem::path& dir,
                                                        std::size_t index);
  [[nodiscard]] static std::filesystem::path depth_file(const std::filesystem::path& dir,
                                                        std::size_t index);
};

/// Reads a recording frame by frame.
class RecordedSequenceSource final : public FrameSource {
 public:
  /// Opens `dir`: reads the calibration and the timestamps and checks that every listed frame's
  /// two images exist. The images themselves are decoded (and checked) by next().
  /// @throws RecordingError: missing directory or file, bad calibration key, malformed or
  ///         non-monotonic timestamps line.
  explicit RecordedSequenceSource(const std::filesystem::path& dir);

  /// Decodes the next frame into `frame` (kEnd after the last one).
  /// @throws RecordingError: an image that cannot be decoded, or whose size, channel count or
  ///         bit depth does not match the calibration and the format.
  [[nodiscard]] FrameStatus next(RgbdFrame& frame) override;

  [[nodiscard]] std::size_t frame_count() const { return entries_.size(); }
  [[nodiscard]] const CameraModel& camera() const { return camera_; }
  /// The next next() returns frame `index` (0 = from the start).
  void seek(std::size_t index);

 private:
  struct Entry {
    std::uint64_t sequence;
    std::int64_t capture_time_ns;
  };
  std::filesystem::path dir_;
  CameraModel camera_;
  std::vector<Entry> entries_;
  std::size_t next_ = 0;
};

struct RecordingWriterOptions {
  int png_compression = 1;  ///< 0 (none, fastest) … 9 (smallest); lossless either way
  bool overwrite = false;   ///< replace an existing recording in the directory
};

/// Writes frames in the recording format. Each write() appends one line to timestamps.txt and
/// flushes it, so a recording cut short (a crash) stays readable up to its last whole frame.
class RecordingWriter {
 public:
  /// Creates `dir` (and its color/ and depth/ folders) and writes the calibration.
  /// @throws RecordingError if `dir` already holds a recording and !options.overwrite, or if
  ///         anything cannot be created.
  RecordingWriter(const std::filesystem::path& dir, const CameraModel& camera,
                  RecordingWriterOptions options = {});

  /// Appends a frame. @throws RecordingError (naming the file) when the frame's camera model
  /// differs from the recording's, its buffers do not match its size, its sequence number or
  /// capture time does not increase, or an image cannot be written.
  void write(const RgbdFrame& frame);

  [[nodiscard]] std::size_t frame_count() const { return count_; }
  [[nodiscard]] const std::filesystem::path& directory() const { return dir_; }

 private:
  std::filesystem::path dir_;
  CameraModel camera_;
  RecordingWriterOptions options_;
  std::ofstream timestamps_;
  std::size_t count_ = 0;
  std::optional<std::uint64_t> last_sequence_;
  std::int64_t last_time_ns_ = 0;
};

}  // namespace imp::host
