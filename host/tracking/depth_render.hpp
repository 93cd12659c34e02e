// Renders the depth of a triangle surface as seen by a pinhole camera into a z-buffer of reduced
// resolution (the tracker's visibility test), and reduces an observed depth image to the same
// resolution. Pure functions, no I/O; allocation-free on buffers of the right size.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"

namespace imp::host::tracking {

/// The camera at 1/downsample resolution: pixel (u, v) covers full-resolution pixels
/// [u·ds, (u+1)·ds) × [v·ds, (v+1)·ds).
struct ReducedCamera {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  int downsample = 1;
  Eigen::Isometry3d T_camera_base = Eigen::Isometry3d::Identity();

  [[nodiscard]] std::size_t pixel_count() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

/// False when the intrinsics are not finite and positive or the extrinsics not finite.
[[nodiscard]] bool make_reduced_camera(const CameraModel& camera, int downsample,
                                       ReducedCamera& out);

/// Nearest depth [m] along the optical axis of the triangles `triangles` (node indices into
/// `nodes`, base frame) per reduced pixel; +∞ where no triangle covers the pixel centre.
/// Triangles with a corner closer than `near_m` to the camera plane are skipped.
/// `zbuffer` has camera.pixel_count() entries. @note allocation-free.
void render_depth(const ReducedCamera& camera, std::span<const Eigen::Vector3d> nodes,
                  std::span<const std::array<int, 3>> triangles, double near_m,
                  std::span<float> zbuffer);

/// Smallest valid observed depth [m] in each reduced pixel's block (+∞ where none is valid).
/// `depth` holds full-resolution counts of `depth_unit_m`, 0 = no measurement.
/// @note allocation-free.
void reduce_observed_depth(const ReducedCamera& camera, int full_width, int full_height,
                           std::span<const std::uint16_t> depth, double depth_unit_m,
                           std::span<float> reduced);

}  // namespace imp::host::tracking
