// Configuration binding of the camera model (intrinsics, extrinsics, depth unit), so that
// calibration files go through the project's TOML layer (shared/config).
//
// File layout (every key required when read by load_camera_model):
//
//   depth_unit_m = 0.001                 # metres per depth count
//   [intrinsics]
//   width = 640                          # pixels
//   height = 480
//   fx = 615.0                           # focal lengths and principal point, pixels
//   fy = 615.0
//   cx = 319.5
//   cy = 239.5
//   [extrinsics]                         # T_base_camera: p_base = R · p_camera + t
//   rotation = [1, 0, 0, 0, 1, 0, 0, 0, 1]   # R, row-major, orthonormal with det +1
//   translation_m = [0, 0, 0]            # t [m]
#pragma once

#include <filesystem>
#include <string>

#include "host/camera/rgbd_frame.hpp"
#include "shared/config/config.hpp"

namespace imp::host {

void bind(config::Section& s, PinholeIntrinsics& intrinsics);
/// Binds T_base_camera as a row-major rotation and a translation; when reading, a rotation that
/// is not orthonormal with determinant +1 (tolerance 1e-6) is reported on `rotation`.
void bind_pose(config::Section& s, Eigen::Isometry3d& T_base_camera);
void bind(config::Section& s, CameraModel& camera);

/// Reads a calibration file. Every key of the layout above must be present.
/// @throws config::ConfigError naming the file and the key (missing, unknown, wrong type, out of
///         range, not a rotation, principal point outside the image).
[[nodiscard]] CameraModel load_camera_model(const std::filesystem::path& file);

/// The model as TOML text in the layout above, every number written with the shortest digits
/// that read back to the same double, so that write → load_camera_model is bit-exact.
[[nodiscard]] std::string camera_model_to_toml(const CameraModel& camera);

}  // namespace imp::host
