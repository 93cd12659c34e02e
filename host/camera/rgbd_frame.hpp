// One RGB-D frame as the host receives it, whatever the source (simulator, recording, camera).
//
// Frames: the camera frame follows the OpenCV convention (x right, y down, z forward along the
// optical axis); T_base_camera maps camera coordinates into the robot base frame. Depth is stored
// as a real sensor delivers it: unsigned 16-bit counts of `depth_unit_m` (0 = no measurement),
// colour as 8-bit BGR. Plain std::vector storage keeps OpenCV headers out of this header.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

namespace imp::host {

/// Pinhole intrinsics of a depth-registered colour camera (no distortion), pixels.
struct PinholeIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 615.0;
  double fy = 615.0;
  double cx = 319.5;
  double cy = 239.5;
};

/// Everything needed to turn a depth pixel into a point in the robot base frame.
struct CameraModel {
  PinholeIntrinsics intrinsics;
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  double depth_unit_m = 0.001;  ///< metres per depth count (RealSense default: 1 mm)
};

struct RgbdFrame {
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;  ///< capture instant on the run's clock
  CameraModel camera;
  std::vector<std::uint16_t> depth;  ///< width*height, row-major
  std::vector<std::uint8_t> bgr;     ///< width*height*3, row-major
  /// The robot's tool point in the base frame at about the capture instant, when the host knows
  /// it (the target's ControllerStatus; the dry run's controller): the point cloud keeps
  /// `tool_clearance_m` away from it. Not part of recordings or camera samples.
  std::optional<Eigen::Vector3d> tool_position_m;

  [[nodiscard]] int width() const { return camera.intrinsics.width; }
  [[nodiscard]] int height() const { return camera.intrinsics.height; }
  [[nodiscard]] double depth_m(int u, int v) const {
    return depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(width()) +
                 static_cast<std::size_t>(u)] *
           camera.depth_unit_m;
  }
};

}  // namespace imp::host
