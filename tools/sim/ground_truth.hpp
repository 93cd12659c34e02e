// Ground-truth logs of a simulation run, written to a directory (layout: docs/ground-truth.md):
//   scenario.toml  the scenario as run (every key)
//   camera.csv     intrinsics, depth unit and T_base_camera of the camera
//   physics.csv    one row per physics step: time, R(t), joint state and torques, tool pose and
//                  velocity, the contact as an ideal force sensor reports it
//   frames.csv     one row per camera frame: time, R(t), pixel counts, patch visible fraction
//   masks.bin      per camera frame the label image (background / object / robot), run-length
//                  encoded
//   depth_<seq>.pgm, color_<seq>.ppm   optional snapshots of the delivered frames
// Numbers are written in the shortest form that reads back to the same double, so two runs are
// identical byte for byte exactly when their values are.
#pragma once

#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "host/camera/rgbd_frame.hpp"
#include "tools/sim/renderer.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/world.hpp"

namespace imp::sim {

/// Magic of masks.bin ("IMPMASK1"), then u32 width, u32 height (little-endian).
inline constexpr char kMaskFileMagic[8] = {'I', 'M', 'P', 'M', 'A', 'S', 'K', '1'};

/// Run-length encodes a label image row-major: each run is one u32 with the label in bits
/// 30–31 and the length (≥ 1) in bits 0–29.
void encode_label_runs(std::span<const std::uint8_t> labels, std::vector<std::uint32_t>& runs);
/// The inverse; throws std::runtime_error if the runs do not cover exactly `pixel_count`.
void decode_label_runs(std::span<const std::uint32_t> runs, std::size_t pixel_count,
                       std::vector<std::uint8_t>& labels);

/// Writes a 16-bit binary PGM (big-endian samples, as the format requires).
void write_pgm16(const std::string& path, int width, int height,
                 std::span<const std::uint16_t> values);
/// Writes a binary PPM (RGB) from BGR pixels.
void write_ppm_from_bgr(const std::string& path, int width, int height,
                        std::span<const std::uint8_t> bgr);

class GroundTruthLog {
 public:
  /// Creates `dir` (and parents) and opens the files; throws std::runtime_error naming the path
  /// on failure. `frame_images_every` > 0 also writes every n-th frame as PGM/PPM.
  GroundTruthLog(const std::string& dir, const Scenario& scenario, const World& world,
                 const host::CameraModel& camera, std::int64_t frame_images_every = 0);
  ~GroundTruthLog();
  GroundTruthLog(const GroundTruthLog&) = delete;
  GroundTruthLog& operator=(const GroundTruthLog&) = delete;

  /// log_step() and log_frame() write different files and may run on two threads (each always
  /// on the same one), as in the real-time runner.
  void log_step(const StepRecord& step);
  void log_frame(const host::RgbdFrame& frame, const FrameGroundTruth& truth);
  /// Flushes every file; throws std::runtime_error if a write failed.
  void flush();

  [[nodiscard]] const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::int64_t images_every_ = 0;
  std::ofstream physics_;
  std::ofstream frames_;
  std::ofstream masks_;
  std::string step_line_;
  std::string frame_line_;
  std::vector<std::uint32_t> runs_;
};

}  // namespace imp::sim
