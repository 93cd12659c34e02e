// A synthetic inflating hemisphere seen by a pinhole camera, for the tracker's tests and
// benchmark (independent of the simulator library): ray-cast clouds and depth images with depth
// noise, a cylindrical occluder (the robot's arm) and optional outlier points.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"
#include "host/pointcloud/point_cloud.hpp"

namespace imp::host::testing {

struct BalloonScene {
  Eigen::Vector3d centre_m{0.26, 0.025, 0.08};  ///< centre of the flat base, robot base frame
  double r_min_m = 0.10;
  double r_max_m = 0.11;
  double frequency_hz = 0.5;
  /// A non-uniform deformation on top of the breathing: the dome becomes an ellipsoid with
  /// semi-axes R·(1 + e), R·(1 − e), R along x, y, z, e = squeeze·sin(2π f t). 0: a sphere.
  double squeeze = 0.0;
  /// Camera: at `eye`, looking at the centre + (0, 0, 0.04).
  Eigen::Vector3d eye_m{0.26, -0.42, 0.50};
  int stride_px = 3;              ///< cloud: one ray every stride pixels in u and v
  double depth_noise_m = 0.0005;  ///< σ along the ray
  bool occluder = true;
  /// Occluder: an infinite cylinder of this radius whose axis passes through `occluder_point`
  /// along `occluder_axis` (between the camera and the balloon).
  double occluder_radius_m = 0.02;
  Eigen::Vector3d occluder_point_m{0.27, -0.08, 0.20};
  Eigen::Vector3d occluder_axis{0.3, 0.2, 1.0};
  double outlier_fraction = 0.0;  ///< extra points, 1–4 cm in front of the surface or scattered
  int contour_px = 3;             ///< weights ramp from 0.2 to 1 over this many cloud rows/cols

  [[nodiscard]] double radius(double t_s) const;
  /// Semi-axes of the dome at t (all equal to radius(t) without squeeze).
  [[nodiscard]] Eigen::Vector3d semi_axes(double t_s) const;
  /// Signed distance of p from the dome's surface along the ray from the centre at t:
  /// |p − c| minus the surface's distance from c in p's direction (> 0 outside).
  [[nodiscard]] double radial_error(double t_s, const Eigen::Vector3d& p) const;
  [[nodiscard]] CameraModel camera() const;
};

struct SyntheticFrame {
  PointCloud cloud;
  std::vector<std::uint16_t> depth;  ///< full resolution, only when asked for
  double radius_m = 0.0;           ///< R(t), the mean semi-axis
  double occluded_fraction = 0.0;  ///< of the balloon's rays that hit the occluder first
};

/// Frame at time t. `with_depth`: also render the full-resolution depth image.
[[nodiscard]] SyntheticFrame make_frame(const BalloonScene& scene, double t_s, bool with_depth,
                                        std::mt19937& rng);

}  // namespace imp::host::testing
