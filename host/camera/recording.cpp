#include "host/camera/recording.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "host/camera/camera_model_config.hpp"
#include "shared/config/config.hpp"

namespace imp::host {
namespace fs = std::filesystem;
namespace {

constexpr const char* kTimestampsHeader =
    "# imp recording v1: one line per frame: <index> <sequence> <capture_time_ns>";

std::string depth_name(int cv_depth) {
  switch (cv_depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unknown";
  }
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Decodes `file` and checks it against the expected layout; returns the decoded image.
cv::Mat read_image(const fs::path& file, int width, int height, int cv_depth, int channels,
                   const char* what) {
  if (!fs::is_regular_file(file)) throw RecordingError(file, std::string("missing ") + what);
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) {
    throw RecordingError(file, std::string("cannot be decoded as an image (") + what + ")");
  }
  if (img.depth() != cv_depth) {
    throw RecordingError(file, std::string(what) + " has " + depth_name(img.depth()) +
                                   " samples, expected " + depth_name(cv_depth));
  }
  if (img.channels() != channels) {
    throw RecordingError(file, std::string(what) + " has " + std::to_string(img.channels()) +
                                   " channel(s), expected " + std::to_string(channels));
  }
  if (img.cols != width || img.rows != height) {
    throw RecordingError(file, std::string(what) + " is " + size_text(img.cols, img.rows) +
                                   ", the calibration says " + size_text(width, height));
  }
  return img.isContinuous() ? img : img.clone();
}

bool same_camera(const CameraModel& a, const CameraModel& b) {
  const auto& ka = a.intrinsics;
  const auto& kb = b.intrinsics;
  return ka.width == kb.width && ka.height == kb.height && ka.fx == kb.fx && ka.fy == kb.fy &&
         ka.cx == kb.cx && ka.cy == kb.cy && a.depth_unit_m == b.depth_unit_m &&
         a.T_base_camera.matrix() == b.T_base_camera.matrix();
}

void make_directory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw RecordingError(dir, "cannot create the directory: " + ec.message());
  }
}

}  // namespace

RecordingError::RecordingError(const fs::path& file, const std::string& problem)
    : std::runtime_error(file.string() + ": " + problem), file_(file) {}

fs::path RecordingLayout::color_file(const fs::path& dir, std::size_t index) {
  std::array<char, 32> name{};
  std::snprintf(name.data(), name.size(), "%06zu.png", index);
  return dir / kColorDir / name.data();
}

fs::path RecordingLayout::depth_file(const fs::path& dir, std::size_t index) {
  std::array<char, 32> name{};
  std::snprintf(name.data(), name.size(), "%06zu.png", index);
  return dir / kDepthDir / name.data();
}

// ---- reader ------------------------------------------------------------------------------------

RecordedSequenceSource::RecordedSequenceSource(const fs::path& dir) : dir_(dir) {
  if (!fs::is_directory(dir_)) throw RecordingError(dir_, "not a directory (no recording here)");

  const fs::path calibration = dir_ / RecordingLayout::kCalibration;
  if (!fs::is_regular_file(calibration)) {
    throw RecordingError(calibration, "missing calibration file");
  }
  try {
    camera_ = load_camera_model(calibration);
  } catch (const config::ConfigError& e) {
    throw RecordingError(calibration, std::string("bad calibration: ") + e.what());
  }

  const fs::path stamps = dir_ / RecordingLayout::kTimestamps;
  std::ifstream in(stamps);
  if (!in) throw RecordingError(stamps, "missing timestamps file");
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    long long index = -1;
    unsigned long long sequence = 0;
    long long time_ns = 0;
    std::string rest;
    const std::string where = "line " + std::to_string(line_no) + ": ";
    if (!(fields >> index >> sequence >> time_ns) || (fields >> rest)) {
      throw RecordingError(stamps, where + "expected \"<index> <sequence> <capture_time_ns>\", " +
                                       "found \"" + line + "\"");
    }
    if (index != static_cast<long long>(entries_.size())) {
      throw RecordingError(stamps, where + "frame index " + std::to_string(index) +
                                       ", expected " + std::to_string(entries_.size()) +
                                       " (indices count up from 0)");
    }
    if (!entries_.empty()) {
      const Entry& prev = entries_.back();
      if (static_cast<std::int64_t>(time_ns) <= prev.capture_time_ns) {
        throw RecordingError(stamps, where + "non-monotonic timestamps: capture_time_ns " +
                                         std::to_string(time_ns) + " is not after " +
                                         std::to_string(prev.capture_time_ns));
      }
      if (sequence <= prev.sequence) {
        throw RecordingError(stamps, where + "sequence " + std::to_string(sequence) +
                                         " is not after " + std::to_string(prev.sequence));
      }
    }
    entries_.push_back({static_cast<std::uint64_t>(sequence), static_cast<std::int64_t>(time_ns)});
  }
  if (entries_.empty()) throw RecordingError(stamps, "no frames listed");

  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const fs::path color = RecordingLayout::color_file(dir_, i);
    const fs::path depth = RecordingLayout::depth_file(dir_, i);
    if (!fs::is_regular_file(color)) {
      throw RecordingError(color, "missing colour image of frame " + std::to_string(i));
    }
    if (!fs::is_regular_file(depth)) {
      throw RecordingError(depth, "missing depth image of frame " + std::to_string(i));
    }
  }
}

FrameStatus RecordedSequenceSource::next(RgbdFrame& frame) {
  if (next_ >= entries_.size()) return FrameStatus::kEnd;
  const std::size_t i = next_;
  const int w = camera_.intrinsics.width;
  const int h = camera_.intrinsics.height;
  const cv::Mat color =
      read_image(RecordingLayout::color_file(dir_, i), w, h, CV_8U, 3, "colour image");
  const cv::Mat depth =
      read_image(RecordingLayout::depth_file(dir_, i), w, h, CV_16U, 1, "depth image");

  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  frame.sequence = entries_[i].sequence;
  frame.capture_time_ns = entries_[i].capture_time_ns;
  frame.camera = camera_;
  frame.bgr.resize(3 * n);
  std::memcpy(frame.bgr.data(), color.data, 3 * n);
  frame.depth.resize(n);
  std::memcpy(frame.depth.data(), depth.data, n * sizeof(std::uint16_t));
  ++next_;
  return FrameStatus::kFrame;
}

void RecordedSequenceSource::seek(std::size_t index) {
  if (index > entries_.size()) {
    throw std::out_of_range("RecordedSequenceSource::seek: frame " + std::to_string(index) +
                            " of a recording with " + std::to_string(entries_.size()));
  }
  next_ = index;
}

// ---- writer ------------------------------------------------------------------------------------

RecordingWriter::RecordingWriter(const fs::path& dir, const CameraModel& camera,
                                 RecordingWriterOptions options)
    : dir_(dir), camera_(camera), options_(options) {
  if (options_.png_compression < 0 || options_.png_compression > 9) {
    throw RecordingError(dir_, "png_compression " + std::to_string(options_.png_compression) +
                                   " outside [0, 9]");
  }
  const fs::path stamps = dir_ / RecordingLayout::kTimestamps;
  if (fs::exists(stamps) && !options_.overwrite) {
    throw RecordingError(stamps, "a recording already exists here (set overwrite to replace it)");
  }
  make_directory(dir_);
  if (options_.overwrite) {
    std::error_code ec;
    fs::remove_all(dir_ / RecordingLayout::kColorDir, ec);
    fs::remove_all(dir_ / RecordingLayout::kDepthDir, ec);
  }
  make_directory(dir_ / RecordingLayout::kColorDir);
  make_directory(dir_ / RecordingLayout::kDepthDir);

  const fs::path calibration = dir_ / RecordingLayout::kCalibration;
  {
    std::ofstream out(calibration, std::ios::trunc);
    out << camera_model_to_toml(camera_);
    if (!out) throw RecordingError(calibration, "cannot write the calibration");
  }
  timestamps_.open(stamps, std::ios::trunc);
  timestamps_ << kTimestampsHeader << '\n';
  timestamps_.flush();
  if (!timestamps_) throw RecordingError(stamps, "cannot write the timestamps file");
}

void RecordingWriter::write(const RgbdFrame& frame) {
  const fs::path color_path = RecordingLayout::color_file(dir_, count_);
  const fs::path depth_path = RecordingLayout::depth_file(dir_, count_);
  const fs::path stamps = dir_ / RecordingLayout::kTimestamps;
  if (!same_camera(frame.camera, camera_)) {
    throw RecordingError(stamps, "frame " + std::to_string(frame.sequence) +
                                     " has a different camera model than the recording");
  }
  const int w = camera_.intrinsics.width;
  const int h = camera_.intrinsics.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (frame.bgr.size() != 3 * n || frame.depth.size() != n) {
    throw RecordingError(color_path, "frame " + std::to_string(frame.sequence) + " holds " +
                                         std::to_string(frame.bgr.size()) + " colour bytes and " +
                                         std::to_string(frame.depth.size()) +
                                         " depth samples, expected " + std::to_string(3 * n) +
                                         " and " + std::to_string(n) + " for " + size_text(w, h));
  }
  if (last_sequence_ && frame.sequence <= *last_sequence_) {
    throw RecordingError(stamps, "sequence " + std::to_string(frame.sequence) +
                                     " is not after " + std::to_string(*last_sequence_));
  }
  if (last_sequence_ && frame.capture_time_ns <= last_time_ns_) {
    throw RecordingError(stamps, "non-monotonic timestamps: capture_time_ns " +
                                     std::to_string(frame.capture_time_ns) + " is not after " +
                                     std::to_string(last_time_ns_));
  }

  const std::vector<int> params{cv::IMWRITE_PNG_COMPRESSION, options_.png_compression};
  // cv::Mat wraps the frame's buffers without copying; imwrite only reads them.
  const cv::Mat color(h, w, CV_8UC3, const_cast<std::uint8_t*>(frame.bgr.data()));
  const cv::Mat depth(h, w, CV_16UC1, const_cast<std::uint16_t*>(frame.depth.data()));
  if (!cv::imwrite(color_path.string(), color, params)) {
    throw RecordingError(color_path, "cannot write the colour image");
  }
  if (!cv::imwrite(depth_path.string(), depth, params)) {
    throw RecordingError(depth_path, "cannot write the depth image");
  }
  timestamps_ << count_ << ' ' << frame.sequence << ' ' << frame.capture_time_ns << '\n';
  timestamps_.flush();
  if (!timestamps_) throw RecordingError(stamps, "cannot append to the timestamps file");
  last_sequence_ = frame.sequence;
  last_time_ns_ = frame.capture_time_ns;
  ++count_;
}

}  // namespace imp::host
