// A synthetic RGB-D scene for the perception tests: a Lambert-shaded hemispherical balloon on a
// textured table in front of a wall, a dark capsule arm between the camera and the balloon, depth
// noise σ = a·z², 1 mm quantisation, holes at grazing incidence, random dropouts and colour noise.
// Ray-cast at pixel centres, so the ground-truth masks are exact. Deterministic given the seed.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "host/camera/mask.hpp"
#include "host/camera/rgbd_frame.hpp"

namespace imp::host::test {

struct Capsule {
  Eigen::Vector3d a_base_m;
  Eigen::Vector3d b_base_m;
  double radius_m = 0.03;
};

struct SyntheticScene {
  PinholeIntrinsics intrinsics;  ///< 640×480, f = 615 px by default
  Eigen::Vector3d camera_base_m{0.05, -0.10, 0.55};
  Eigen::Vector3d look_at_base_m{0.25, 0.025, 0.12};
  Eigen::Vector3d balloon_centre_base_m{0.26, 0.025, 0.08};  ///< the table is at this height
  double balloon_radius_m = 0.10;
  std::vector<Capsule> robot;  ///< empty: no robot in view
  double depth_noise_a = 0.0042;    ///< σ(z) = a·z² [m⁻¹]; 0: no noise
  double dropout_probability = 0.003;
  double grazing_hole_deg = 82.0;   ///< no depth beyond this incidence angle
  double colour_noise = 2.0;        ///< σ per channel [8-bit counts]
  std::uint64_t seed = 1;
};

/// The default arm: shoulder, upper arm and forearm reaching over the balloon's pole, hovering
/// `hover_m` above it; `sweep` in [-1, 1] swings the forearm sideways (for sequences).
[[nodiscard]] std::vector<Capsule> default_arm(const SyntheticScene& scene, double hover_m,
                                               double sweep);

struct SyntheticFrame {
  RgbdFrame frame;
  Mask object;            ///< balloon pixels visible to the camera (ground truth)
  Mask robot;             ///< robot pixels
  double occluded_fraction = 0.0;  ///< balloon pixels hidden by the robot / all balloon pixels
};

[[nodiscard]] SyntheticFrame render(const SyntheticScene& scene, std::uint64_t sequence = 0,
                                    std::int64_t capture_time_ns = 0);

/// n frames at 30 Hz: the balloon breathing between 0.10 and 0.11 m at 0.5 Hz and the arm
/// sweeping across it 3 cm above the pole, hiding 30–60 % of the balloon.
[[nodiscard]] std::vector<SyntheticFrame> breathing_sequence(int n, std::uint64_t seed);

/// T_base_camera for a camera at `eye` looking at `target` (OpenCV axes, base z up).
[[nodiscard]] Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace imp::host::test
