// CPU RGB-D renderer of the simulated world: analytic ray casting of the balloon (a sphere cap
// above its table plane, with a smooth dent where the tool presses), the platform, the room and
// the robot's links (cylinders, spheres and boxes at their current poses, so that the arm
// occludes the object), followed by a D435-like sensor model:
//   depth:  z + σ(z)·N(0,1) with σ(z) = a·z², quantised to depth_unit_m; holes where the
//           incidence angle exceeds a limit and independent random dropouts; 0 outside
//           [min_depth_m, max_depth_m];
//   colour: Lambert shading of each surface's albedo under one directional light plus ambient,
//           additive Gaussian noise per channel.
// Depth is the z coordinate in the camera's optical frame (what RealSense reports), not the ray
// length. Deterministic: the noise comes from a seeded xoshiro256** generator, so the same
// sequence of scenes gives the same frames.
//
// Speed: the room and platform never move and the camera is fixed, so they are ray cast once,
// at construction; per frame only the screen-space bounds of the balloon and of each robot
// primitive are cast, then one pass applies the sensor model to every pixel.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"
#include "tools/sim/balloon.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::sim {

/// A capped cylinder: axis along the local z, from −half_length to +half_length.
struct CylinderShape {
  Eigen::Isometry3d T_base_geom = Eigen::Isometry3d::Identity();
  double radius_m = 0.01;
  double half_length_m = 0.01;
};
struct SphereShape {
  Eigen::Vector3d center_base_m = Eigen::Vector3d::Zero();
  double radius_m = 0.01;
};
/// A box with the given half extents along its local axes.
struct BoxShape {
  Eigen::Isometry3d T_base_geom = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Constant(0.01);
};

/// Robot geometry at one instant, in the base frame.
struct RobotShapes {
  std::vector<CylinderShape> cylinders;
  std::vector<SphereShape> spheres;
  std::vector<BoxShape> boxes;
};

/// What moves: everything the renderer needs for one frame.
struct SceneState {
  std::int64_t t_ns = 0;  ///< capture instant on the run's clock
  double radius_m = 0.1;  ///< R(t)
  Dent dent;              ///< where the tool presses the surface in
  RobotShapes robot;
};

enum class PixelLabel : std::uint8_t { kBackground = 0, kObject = 1, kRobot = 2 };

/// Ground truth of one camera frame.
struct FrameGroundTruth {
  std::uint64_t sequence = 0;
  std::int64_t capture_time_ns = 0;
  double radius_m = 0.0;
  /// PixelLabel per pixel, row-major: which surface is visible there (before any sensor hole).
  std::vector<std::uint8_t> label;
  /// Exact z-depth of the visible surface per pixel [m], no noise, no quantisation, no holes.
  std::vector<float> depth_m;
  std::size_t object_pixels = 0;
  std::size_t robot_pixels = 0;
  std::size_t valid_depth_pixels = 0;  ///< non-zero pixels of the delivered depth image
  /// Fraction of the surface patch (the cap within patch_radius_m geodesic distance of the
  /// pole) that the camera sees: front-facing, inside the image and not occluded by the robot.
  double patch_visible_fraction = 0.0;

  [[nodiscard]] bool is_object(std::size_t index) const {
    return label[index] == static_cast<std::uint8_t>(PixelLabel::kObject);
  }
};

class Renderer {
 public:
  /// Casts the static surroundings once. Throws std::invalid_argument for an unusable camera.
  Renderer(const CameraConfig& camera, const ObjectConfig& object, const SceneConfig& scene);

  [[nodiscard]] const host::CameraModel& camera_model() const { return model_; }

  /// Renders the scene into `frame` and its ground truth into `truth` (both resized on first
  /// use only). `sequence` is copied into both.
  void render(const SceneState& scene, std::uint64_t sequence, host::RgbdFrame& frame,
              FrameGroundTruth& truth);

  /// The visible fraction of the surface patch (see FrameGroundTruth), exact to the sampling.
  [[nodiscard]] double patch_visible_fraction(const SceneState& scene) const;

  /// Unnormalised viewing ray of pixel (u, v) in the base frame, scaled so that its camera-z
  /// component is 1 (a point at ray parameter t has depth z = t).
  [[nodiscard]] Eigen::Vector3d pixel_ray_base(double u, double v) const;

 private:
  void cast_static();
  void cast_balloon(const SceneState& scene);
  void cast_robot(const SceneState& scene);
  void sensor_pass(host::RgbdFrame& frame, FrameGroundTruth& truth);
  [[nodiscard]] bool occluded_by_robot(const RobotShapes& robot, const Eigen::Vector3d& p) const;
  /// Screen-space bounds [u0, u1) x [v0, v1) of a set of base-frame corners; false if empty.
  bool screen_bounds(const Eigen::Vector3d* corners, int count, int& u0, int& u1, int& v0,
                     int& v1) const;
  void write_pixel(std::size_t i, float z, PixelLabel label, const Eigen::Vector3d& normal,
                   const Eigen::Vector3d& ray, const Eigen::Vector3d& albedo);

  CameraConfig camera_;
  ObjectConfig object_;
  SceneConfig scene_;
  host::CameraModel model_;
  Eigen::Vector3d origin_base_m_;
  Eigen::Matrix3d R_base_camera_;
  Eigen::Vector3d center_base_m_;
  Eigen::Vector3d light_base_;
  int width_ = 0;
  int height_ = 0;

  // Static surroundings, cast once.
  std::vector<float> static_depth_;
  std::vector<float> static_cos_incidence_;
  std::vector<float> static_bgr_;
  // Per-frame working buffers (z-buffer and the surface attributes the sensor pass needs).
  std::vector<float> depth_;
  std::vector<float> cos_incidence_;
  std::vector<float> bgr_;
  std::vector<std::uint8_t> label_;

  std::array<std::uint64_t, 4> rng_{};
  std::vector<float> gaussian_table_;  ///< 4096 equiprobable quantiles of N(0, 1), unit σ
};

}  // namespace imp::sim
