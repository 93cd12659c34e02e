// A simulation scenario: one TOML file describing the world (balloon, surroundings, camera, arm,
// actuators) and the run (physics step, duration, seeds). The member initialisers are the
// defaults, which reproduce the paper's set-up (Sec. V-B): a hemispherical balloon centred at
// (0.26, 0.025, 0.08) m in the robot base frame breathing between R = 0.10 m and 0.11 m at
// 0.5 Hz, seen by a RealSense-D435-class RGB-D camera (640x480, 30 Hz) placed behind and above
// the robot so that the arm occludes part of the balloon (paper Fig. 1c).
//
// Frames: every position/direction is in the robot base frame (z up, the arm's base at the
// origin) unless its name says otherwise. Units: metres, seconds, radians, newtons.
// The reference of every key is docs/scenarios.md (generated from the bind() functions below).
//
// Not for the real-time path: reading allocates and throws config::ConfigError.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "host/camera/rgbd_frame.hpp"
#include "protocol/capacities.hpp"
#include "shared/config/config.hpp"
#include "target/bus/joint_bus.hpp"

namespace imp::sim {

inline constexpr std::size_t kMaxJoints = proto::kMaxJoints;

/// Penetration-force law of the tool tip pressing on the balloon (see balloon.hpp):
/// F = k(R)·δ + c·δ·δ̇, never negative, k linear in R between the two end values.
struct ContactConfig {
  double tip_radius_m = 0.006;                ///< radius of the tool tip sphere
  double stiffness_at_r_min_n_per_m = 250.0;  ///< k at R = r_min (less air: softer)
  double stiffness_at_r_max_n_per_m = 400.0;  ///< k at R = r_max
  double damping_n_s_per_m2 = 300.0;          ///< c of the Hunt–Crossley-like term c·δ·δ̇
  double dent_radius_m = 0.03;  ///< geodesic radius of the rendered dent around the contact
};

enum class ObjectMotion { kStill, kDeforming };

/// The hemispherical balloon on its platform (the platform top is at the centre height).
struct ObjectConfig {
  std::array<double, 3> center_base_m{0.26, 0.025, 0.08};
  ObjectMotion motion = ObjectMotion::kDeforming;
  double r_min_m = 0.10;
  double r_max_m = 0.11;
  double still_radius_m = 0.10;  ///< R when motion = still
  double frequency_hz = 0.5;     ///< breathing frequency f when deforming
  double phase_rad = 0.0;        ///< φ in R(t) = r_min + (r_max − r_min)(1 − cos(2πft + φ))/2
  double patch_radius_m = 0.04;  ///< geodesic radius of the surface patch around the pole
  std::int64_t patch_samples = 400;  ///< area-uniform samples for the patch's visible fraction
  std::array<double, 3> albedo_bgr{50.0, 70.0, 215.0};  ///< colour of the balloon, 0..255
  ContactConfig contact;
};

enum class CameraPoseMode { kLookAt, kRpy };

/// Depth and colour sensor imperfections. Every term can be switched off by setting it to 0.
struct NoiseConfig {
  bool enabled = true;  ///< master switch: false renders the exact (quantised) depth and colour
  /// σ(z) = a·z² [m]; D435-like: subpixel 0.08 / (focal 385 px · baseline 0.05 m) ≈ 0.0042 1/m.
  double depth_sigma_coeff_per_m = 0.0042;
  double max_incidence_deg = 78.0;      ///< holes where the incidence angle exceeds this
  double dropout_probability = 0.005;   ///< independent random holes per pixel
  double color_sigma = 2.0;             ///< additive colour noise per channel, 8-bit counts
};

struct CameraConfig {
  host::PinholeIntrinsics intrinsics;  ///< D435 colour stream at 640x480 (depth registered)
  CameraPoseMode pose = CameraPoseMode::kLookAt;
  std::array<double, 3> position_base_m{-0.32, -0.10, 0.60};
  std::array<double, 3> look_at_base_m{0.26, 0.025, 0.13};
  std::array<double, 3> up_base{0.0, 0.0, 1.0};
  /// Optical frame orientation when pose = rpy: R_base_camera = Rz(yaw)·Ry(pitch)·Rx(roll).
  std::array<double, 3> rpy_rad{0.0, 0.0, 0.0};
  double rate_hz = 30.0;
  double depth_unit_m = 0.001;
  double min_depth_m = 0.11;  ///< nearer surfaces give no depth (D435 minimum range)
  double max_depth_m = 4.0;   ///< farther surfaces give no depth
  NoiseConfig noise;
  std::int64_t seed = 11;  ///< seed of the camera's noise generator

  /// The camera pose in the base frame (OpenCV optical frame: x right, y down, z forward).
  [[nodiscard]] Eigen::Isometry3d T_base_camera() const;
  [[nodiscard]] host::CameraModel model() const;
};

/// The static surroundings the renderer draws (the camera does not move, so they are cached).
struct SceneConfig {
  /// x and y extent of the platform the balloon sits on, centred under it; its top is the
  /// balloon's base plane (z = centre height), it stands on the floor (z = 0).
  std::array<double, 2> platform_size_m{0.30, 0.36};
  std::array<double, 3> room_min_base_m{-1.5, -1.5, 0.0};  ///< walls and floor of the room
  std::array<double, 3> room_max_base_m{2.0, 1.5, 2.2};
  std::array<double, 3> light_direction_base{-0.35, 0.25, 1.0};  ///< towards the light
  double ambient = 0.35;  ///< ambient share of the Lambert shading, 0..1
};

enum class InitialPose { kJoints, kIk };

struct RobotConfig {
  std::string urdf;  ///< empty: the repository's target/robot/imp_arm5.urdf
  InitialPose initial = InitialPose::kIk;
  std::vector<double> initial_joints_rad{0.0, 0.0, 0.0, 0.0, 0.0};
  double ik_offset_m = 0.03;  ///< initial = ik: tool tip this far above the pole, pointing down
  /// Joint torque saturation of the simulated joints; empty: the URDF's effort limits.
  std::vector<double> torque_limits_nm;
};

/// One emulated actuator: the controller's view of it (bus::ActuatorConfig: motor id, reply CAN
/// id, direction, offset, MIT field scaling, torque limit — the same keys the target's JointBus
/// reads, so one [[actuator]] table serves both sides) plus the emulation's fault schedule.
/// The emulated motor saturates its output torque at ±torque_limit.
struct EmulatedActuator {
  bus::ActuatorConfig bus;
  double silent_from_s = -1.0;  ///< stops replying from this time on (fault tests); < 0: never
};

struct ActuatorsConfig {
  std::size_t count = 5;
  std::array<EmulatedActuator, kMaxJoints> actuator{};
  double reply_latency_s = 0.0003;      ///< command received → reply sent
  double frame_loss_probability = 0.0;  ///< each command and each reply is lost with this
  ActuatorsConfig();

  /// The controller-side configuration of the same actuators (for a JointBus on the far end).
  [[nodiscard]] bus::JointBusConfig joint_bus_config() const;
};

struct PhysicsConfig {
  double timestep_s = 0.001;  ///< 1 kHz
  std::array<double, 3> gravity_m_s2{0.0, 0.0, -9.81};
  bool joint_damping = true;   ///< keep the URDF's joint damping
  bool joint_friction = true;  ///< keep the URDF's joint friction (MuJoCo frictionloss)
  /// Reflected rotor inertia of each joint's servo (MuJoCo armature) [kg·m²]: rotor inertia ×
  /// gear ratio². MX-64 class: ~1e-7 kg·m² × 200² ≈ 0.004; MX-28 class: ≈ 0.001. Empty: none.
  std::vector<double> joint_armature_kg_m2{0.004, 0.004, 0.004, 0.001, 0.001};
};

struct RunConfig {
  double duration_s = 20.0;
  std::int64_t seed = 1;  ///< seed of everything random except the camera (frame loss, …)
};

struct Scenario {
  std::string name = "default";
  RunConfig run;
  PhysicsConfig physics;
  ObjectConfig object;
  CameraConfig camera;
  SceneConfig scene;
  RobotConfig robot;
  ActuatorsConfig actuators;
};

void bind(config::Section& s, ContactConfig& c);
void bind(config::Section& s, ObjectConfig& o);
void bind(config::Section& s, NoiseConfig& n);
void bind(config::Section& s, CameraConfig& c);
void bind(config::Section& s, SceneConfig& c);
void bind(config::Section& s, RobotConfig& r);
void bind(config::Section& s, EmulatedActuator& a);
void bind(config::Section& s, ActuatorsConfig& a);
void bind(config::Section& s, PhysicsConfig& p);
void bind(config::Section& s, RunConfig& r);
void bind(config::Section& s, Scenario& sc);

/// Reads a scenario file; throws config::ConfigError naming file, key and value of each issue.
[[nodiscard]] Scenario load_scenario(const std::string& file);
/// Same for text in memory (`name` stands for the file name in messages).
[[nodiscard]] Scenario load_scenario_string(std::string_view text, std::string_view name,
                                            const std::string& base_dir = ".");
/// The scenario as TOML (every key, with its documentation as comments).
[[nodiscard]] std::string to_toml(const Scenario& sc);
/// The reference table of every key with the defaults (embedded verbatim in docs/scenarios.md).
[[nodiscard]] std::string scenario_reference_markdown();

/// The URDF the scenario's robot uses (robot.urdf, or the repository's arm when empty).
[[nodiscard]] std::string resolved_urdf_path(const RobotConfig& r);

}  // namespace imp::sim
