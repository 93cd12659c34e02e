#include "host/camera/recording.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "host/camera/camera_model_config.hpp"

namespace imp::host {
namespace {
namespace fs = std::filesystem;

// A fresh directory per test under the system temp dir (removed at the end).
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("imp_recording_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

CameraModel test_camera() {
  CameraModel c;
  c.intrinsics = {64, 48, 61.5, 61.7, 31.25, 23.75};
  c.depth_unit_m = 0.001;
  c.T_base_camera.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  c.T_base_camera.translation() = Eigen::Vector3d(-0.32, -0.1, 0.6);
  return c;
}

RgbdFrame test_frame(const CameraModel& cam, std::uint64_t seq) {
  RgbdFrame f;
  f.camera = cam;
  f.sequence = seq;
  f.capture_time_ns = 1'000'000'000 + static_cast<std::int64_t>(seq) * 33'333'333;
  const auto n = static_cast<std::size_t>(cam.intrinsics.width * cam.intrinsics.height);
  f.depth.resize(n);
  f.bgr.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    f.depth[i] = static_cast<std::uint16_t>((i * 977 + seq * 13) % 65536);  // the full range
    for (std::size_t k = 0; k < 3; ++k) {
      f.bgr[3 * i + k] = static_cast<std::uint8_t>((i * 31 + k * 85 + seq) % 256);
    }
  }
  return f;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::trunc);
  out << text;
}

TEST(Recording, RoundTripIsBitExact) {
  TempDir dir("roundtrip");
  const CameraModel cam = test_camera();
  {
    RecordingWriter writer(dir.path(), cam);
    for (std::uint64_t s = 5; s < 9; ++s)
      writer.write(test_frame(cam, s));
    EXPECT_EQ(writer.frame_count(), 4U);
  }
  RecordedSequenceSource source(dir.path());
  EXPECT_EQ(source.frame_count(), 4U);
  EXPECT_EQ(source.camera().intrinsics.cx, cam.intrinsics.cx);
  EXPECT_EQ(source.camera().T_base_camera.matrix(), cam.T_base_camera.matrix());  // bit-exact
  RgbdFrame f;
  for (std::uint64_t s = 5; s < 9; ++s) {
    ASSERT_EQ(source.next(f), FrameStatus::kFrame);
    const RgbdFrame expect = test_frame(cam, s);
    EXPECT_EQ(f.sequence, s);
    EXPECT_EQ(f.capture_time_ns, expect.capture_time_ns);
    EXPECT_EQ(f.depth, expect.depth);
    EXPECT_EQ(f.bgr, expect.bgr);
    EXPECT_EQ(f.camera.depth_unit_m, cam.depth_unit_m);
  }
  EXPECT_EQ(source.next(f), FrameStatus::kEnd);
  EXPECT_EQ(source.next(f), FrameStatus::kEnd);
  source.seek(2);
  ASSERT_EQ(source.next(f), FrameStatus::kFrame);
  EXPECT_EQ(f.sequence, 7U);
  EXPECT_THROW(source.seek(5), std::out_of_range);
}

TEST(Recording, CalibrationFileRoundTripsExactly) {
  TempDir dir("calibration");
  fs::create_directories(dir.path());
  const CameraModel cam = test_camera();
  write_text(dir.path() / "camera.toml", camera_model_to_toml(cam));
  const CameraModel back = load_camera_model(dir.path() / "camera.toml");
  EXPECT_EQ(back.intrinsics.fx, cam.intrinsics.fx);
  EXPECT_EQ(back.intrinsics.width, cam.intrinsics.width);
  EXPECT_EQ(back.T_base_camera.matrix(), cam.T_base_camera.matrix());
}

TEST(Recording, WriterRefusesToOverwriteUnlessAsked) {
  TempDir dir("overwrite");
  const CameraModel cam = test_camera();
  {
    RecordingWriter w(dir.path(), cam);
    w.write(test_frame(cam, 0));
  }
  const std::string msg = thrown_message([&] { RecordingWriter w(dir.path(), cam); });
  EXPECT_NE(msg.find("timestamps.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("already exists"), std::string::npos) << msg;
  RecordingWriterOptions o;
  o.overwrite = true;
  {
    RecordingWriter w(dir.path(), cam, o);
    w.write(test_frame(cam, 3));
  }
  RecordedSequenceSource s(dir.path());
  EXPECT_EQ(s.frame_count(), 1U);
}

TEST(Recording, WriterRejectsBadFrames) {
  TempDir dir("badframes");
  const CameraModel cam = test_camera();
  RecordingWriter w(dir.path(), cam);
  w.write(test_frame(cam, 10));
  // Sequence must increase.
  EXPECT_NE(thrown_message([&] { w.write(test_frame(cam, 10)); }).find("sequence 10"),
            std::string::npos);
  // Time must increase.
  RgbdFrame early = test_frame(cam, 11);
  early.capture_time_ns = 0;
  EXPECT_NE(thrown_message([&] { w.write(early); }).find("non-monotonic"), std::string::npos);
  // Buffers must match the size.
  RgbdFrame small = test_frame(cam, 12);
  small.depth.resize(10);
  const std::string m = thrown_message([&] { w.write(small); });
  EXPECT_NE(m.find("10 depth samples"), std::string::npos) << m;
  // A different camera.
  CameraModel other = cam;
  other.intrinsics.fx = 600.0;
  EXPECT_NE(thrown_message([&] { w.write(test_frame(other, 13)); }).find("different camera"),
            std::string::npos);
  EXPECT_EQ(w.frame_count(), 1U);
  // Invalid compression level.
  RecordingWriterOptions o;
  o.png_compression = 12;
  TempDir dir2("badcompression");
  EXPECT_NE(thrown_message([&] { RecordingWriter w2(dir2.path(), cam, o); }).find("[0, 9]"),
            std::string::npos);
}

// A recording of 2 frames to corrupt in the tests below.
fs::path make_recording(const TempDir& dir) {
  const CameraModel cam = test_camera();
  RecordingWriter w(dir.path(), cam);
  w.write(test_frame(cam, 0));
  w.write(test_frame(cam, 1));
  return dir.path();
}

// The message names the file and says what is wrong with it.
void expect_error(const fs::path& dir, const fs::path& file, const std::string& problem) {
  try {
    RecordedSequenceSource s(dir);
    RgbdFrame f;
    while (s.next(f) == FrameStatus::kFrame) {
    }
    ADD_FAILURE() << "no error for " << file << " (" << problem << ")";
  } catch (const RecordingError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file) << what;
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
  }
}

TEST(RecordingErrors, MissingDirectoryAndFiles) {
  TempDir dir("missing");
  expect_error(dir.path(), dir.path(), "not a directory");
  make_recording(dir);
  fs::remove(dir.path() / "camera.toml");
  expect_error(dir.path(), dir.path() / "camera.toml", "missing calibration");
}

TEST(RecordingErrors, MissingTimestampsAndImages) {
  TempDir dir("missing_images");
  make_recording(dir);
  fs::remove(RecordingLayout::depth_file(dir.path(), 1));
  expect_error(dir.path(), RecordingLayout::depth_file(dir.path(), 1), "missing depth image");
  fs::remove(RecordingLayout::color_file(dir.path(), 0));
  expect_error(dir.path(), RecordingLayout::color_file(dir.path(), 0), "missing colour image");
  fs::remove(dir.path() / "timestamps.txt");
  expect_error(dir.path(), dir.path() / "timestamps.txt", "missing timestamps");
}

TEST(RecordingErrors, MalformedTimestamps) {
  TempDir dir("timestamps");
  make_recording(dir);
  const fs::path stamps = dir.path() / "timestamps.txt";
  write_text(stamps, "# header\n0 0 100\n1 1 abc\n");
  expect_error(dir.path(), stamps, "line 3: expected");
  write_text(stamps, "0 0 100\n1 1 100\n");
  expect_error(dir.path(), stamps, "non-monotonic");
  write_text(stamps, "0 0 100\n2 1 200\n");
  expect_error(dir.path(), stamps, "frame index 2, expected 1");
  write_text(stamps, "0 5 100\n1 5 200\n");
  expect_error(dir.path(), stamps, "sequence 5 is not after 5");
  write_text(stamps, "0 0 100 7\n");
  expect_error(dir.path(), stamps, "line 1");
  write_text(stamps, "# nothing\n\n");
  expect_error(dir.path(), stamps, "no frames");
}

TEST(RecordingErrors, BadCalibration) {
  TempDir dir("calib");
  make_recording(dir);
  const fs::path calib = dir.path() / "camera.toml";
  std::string text = camera_model_to_toml(test_camera());
  const auto at = text.find("fx = ");
  write_text(calib, text.substr(0, at) + "fx = \"wide\"\n" + text.substr(text.find('\n', at) + 1));
  expect_error(dir.path(), calib, "fx");
  write_text(calib, "depth_unit_m = 0.001\n");
  expect_error(dir.path(), calib, "intrinsics.width");
  // A rotation that is not one.
  CameraModel bad = test_camera();
  bad.T_base_camera.linear()(0, 0) = 0.5;
  write_text(calib, camera_model_to_toml(bad));
  expect_error(dir.path(), calib, "not a rotation");
}

TEST(RecordingErrors, ImagesThatDoNotMatchTheFormat) {
  TempDir dir("images");
  make_recording(dir);
  // A colour image where the depth image should be: 8-bit, 3 channels.
  const fs::path depth1 = RecordingLayout::depth_file(dir.path(), 1);
  fs::copy_file(RecordingLayout::color_file(dir.path(), 1), depth1,
                fs::copy_options::overwrite_existing);
  expect_error(dir.path(), depth1, "depth image has 8-bit unsigned samples, expected 16-bit");
  // Not an image at all.
  write_text(depth1, "not a png");
  expect_error(dir.path(), depth1, "cannot be decoded");
  // The wrong size: a recording of a smaller camera's frame copied in.
  TempDir other("images_small");
  CameraModel small = test_camera();
  small.intrinsics = {32, 24, 30.0, 30.0, 15.5, 11.5};
  {
    RecordingWriter w(other.path(), small);
    w.write(test_frame(small, 0));
  }
  const fs::path color0 = RecordingLayout::color_file(dir.path(), 0);
  fs::copy_file(RecordingLayout::color_file(other.path(), 0), color0,
                fs::copy_options::overwrite_existing);
  expect_error(dir.path(), color0, "colour image is 32x24, the calibration says 64x48");
}

}  // namespace
}  // namespace imp::host
