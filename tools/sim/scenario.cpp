#include "tools/sim/scenario.hpp"

#include <cmath>
#include <string>

#include "tools/sim/internal.hpp"

namespace imp::sim {
namespace {

constexpr std::array<std::pair<ObjectMotion, std::string_view>, 2> kMotionNames{{
    {ObjectMotion::kStill, "still"},
    {ObjectMotion::kDeforming, "deforming"},
}};
constexpr std::array<std::pair<CameraPoseMode, std::string_view>, 2> kPoseNames{{
    {CameraPoseMode::kLookAt, "look_at"},
    {CameraPoseMode::kRpy, "rpy"},
}};
constexpr std::array<std::pair<InitialPose, std::string_view>, 2> kInitialNames{{
    {InitialPose::kJoints, "joints"},
    {InitialPose::kIk, "ik"},
}};

using detail::vec;

}  // namespace

ActuatorsConfig::ActuatorsConfig() {
  // The arm of target/robot/imp_arm5.urdf: MX-64-class waist, shoulder and elbow (6 N·m),
  // MX-28-class wrist (2.5 N·m). Motor ids 1..n in joint order, mini-cheetah scaling.
  for (std::size_t i = 0; i < actuator.size(); ++i) {
    actuator[i].bus.id = static_cast<std::int64_t>(i + 1);
    actuator[i].bus.torque_limit_nm = i >= 3 ? 2.5 : 6.0;
  }
}

bus::JointBusConfig ActuatorsConfig::joint_bus_config() const {
  bus::JointBusConfig c;
  c.joint_count = count;
  for (std::size_t i = 0; i < count; ++i) c.actuators[i] = actuator[i].bus;
  return c;
}

Eigen::Isometry3d CameraConfig::T_base_camera() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = vec(position_base_m);
  if (pose == CameraPoseMode::kRpy) {
    T.linear() = (Eigen::AngleAxisd(rpy_rad[2], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy_rad[1], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy_rad[0], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    return T;
  }
  // Optical frame: z towards the target, x right, y down (image rows grow downwards).
  const Eigen::Vector3d z = (vec(look_at_base_m) - vec(position_base_m)).normalized();
  const Eigen::Vector3d x = z.cross(vec(up_base)).normalized();
  const Eigen::Vector3d y = z.cross(x);
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  return T;
}

host::CameraModel CameraConfig::model() const {
  host::CameraModel m;
  m.intrinsics = intrinsics;
  m.T_base_camera = T_base_camera();
  m.depth_unit_m = depth_unit_m;
  return m;
}

void bind(config::Section& s, ContactConfig& c) {
  s.number("tip_radius_m", c.tip_radius_m, {0.0005, 0.05}, "m",
           "radius of the tool tip sphere that presses on the balloon");
  s.number("stiffness_at_r_min", c.stiffness_at_r_min_n_per_m, {0.0, 1e5}, "N/m",
           "contact stiffness k at R = r_min (less air: softer)");
  s.number("stiffness_at_r_max", c.stiffness_at_r_max_n_per_m, {0.0, 1e5}, "N/m",
           "contact stiffness k at R = r_max; k is linear in R between the two");
  s.number("damping", c.damping_n_s_per_m2, {0.0, 1e6}, "N·s/m²",
           "c in F = k(R)·δ + c·δ·δ̇ (Hunt–Crossley-like: F is continuous at first contact)");
  s.number("dent_radius_m", c.dent_radius_m, {0.001, 0.2}, "m",
           "geodesic radius of the smooth dent the renderer draws around the contact");
}

void bind(config::Section& s, ObjectConfig& o) {
  s.numbers("center_base_m", o.center_base_m, {-5.0, 5.0}, "m",
            "centre of the hemisphere in the robot base frame (also the platform top height)");
  s.enumeration("motion", o.motion, kMotionNames,
                "`still`: R = still_radius_m; `deforming`: R(t) breathes between r_min and r_max");
  s.number("r_min_m", o.r_min_m, {0.01, 1.0}, "m", "smallest radius R_min");
  s.number("r_max_m", o.r_max_m, {0.01, 1.0}, "m", "largest radius R_max (≥ r_min_m)");
  s.number("still_radius_m", o.still_radius_m, {0.01, 1.0}, "m", "R when motion = still");
  s.number("frequency_hz", o.frequency_hz, {0.0, 20.0}, "Hz", "breathing frequency f");
  s.number("phase_rad", o.phase_rad, {-100.0, 100.0}, "rad",
           "φ in R(t) = R_min + (R_max − R_min)(1 − cos(2πft + φ))/2");
  s.number("patch_radius_m", o.patch_radius_m, {0.001, 0.5}, "m",
           "geodesic radius of the surface patch around the pole whose visible fraction is "
           "reported per frame");
  s.integer("patch_samples", o.patch_samples, {16, 100000},
            "area-uniform sample points on the patch for its visible fraction");
  s.numbers("albedo_bgr", o.albedo_bgr, {0.0, 255.0}, "",
            "balloon colour (blue, green, red), 8-bit counts before shading");
  s.table("contact", [&](config::Section& t) { bind(t, o.contact); },
          "Contact of the tool tip with the balloon.");
  if (s.reading()) {
    if (o.r_max_m < o.r_min_m) s.fail("r_max_m", "must not be smaller than r_min_m");
  }
}

void bind(config::Section& s, NoiseConfig& n) {
  s.boolean("enabled", n.enabled,
            "master switch; false gives exact depth (quantised to depth_unit_m) and colour");
  s.number("depth_sigma_coeff", n.depth_sigma_coeff_per_m, {0.0, 1.0}, "1/m",
           "a in σ(z) = a·z² of the Gaussian depth noise; D435-like 0.08 px / (385 px · 0.05 m)");
  s.number("max_incidence_deg", n.max_incidence_deg, {0.0, 90.0}, "deg",
           "holes (depth 0) where the angle between the surface normal and the viewing ray "
           "exceeds this; 90 disables");
  s.number("dropout_probability", n.dropout_probability, {0.0, 1.0}, "",
           "probability of an independent random hole per pixel and frame");
  s.number("color_sigma", n.color_sigma, {0.0, 64.0}, "counts",
           "σ of the additive Gaussian colour noise per channel (8-bit counts)");
}

void bind(config::Section& s, CameraConfig& c) {
  s.integer_as("width", c.intrinsics.width, {16, 4096}, "image width [px]");
  s.integer_as("height", c.intrinsics.height, {16, 4096}, "image height [px]");
  s.number("fx", c.intrinsics.fx, {1.0, 1e5}, "px", "focal length along x");
  s.number("fy", c.intrinsics.fy, {1.0, 1e5}, "px", "focal length along y");
  s.number("cx", c.intrinsics.cx, {-1e4, 1e4}, "px", "principal point x (pixel centres at integers)");
  s.number("cy", c.intrinsics.cy, {-1e4, 1e4}, "px", "principal point y");
  s.enumeration("pose", c.pose, kPoseNames,
                "how the pose is given: `look_at` (position, look_at, up) or `rpy` (position, rpy)");
  s.numbers("position_base_m", c.position_base_m, {-10.0, 10.0}, "m",
            "optical centre in the robot base frame");
  s.numbers("look_at_base_m", c.look_at_base_m, {-10.0, 10.0}, "m",
            "pose = look_at: the point on the optical axis");
  s.numbers("up_base", c.up_base, {-1.0, 1.0}, "",
            "pose = look_at: a direction that appears upwards in the image");
  s.numbers("rpy_rad", c.rpy_rad, {-7.0, 7.0}, "rad",
            "pose = rpy: optical frame (x right, y down, z forward) as R = Rz(yaw)·Ry(pitch)·"
            "Rx(roll), given as [roll, pitch, yaw]");
  s.number("rate_hz", c.rate_hz, {0.1, 1000.0}, "Hz", "frame rate");
  s.number("depth_unit_m", c.depth_unit_m, {1e-6, 0.1}, "m", "metres per 16-bit depth count");
  s.number("min_depth_m", c.min_depth_m, {0.0, 100.0}, "m", "nearer surfaces give no depth");
  s.number("max_depth_m", c.max_depth_m, {0.0, 100.0}, "m", "farther surfaces give no depth");
  s.table("noise", [&](config::Section& t) { bind(t, c.noise); },
          "Depth noise, holes and colour noise of the simulated sensor.");
  s.integer("seed", c.seed, {0, std::numeric_limits<std::int64_t>::max()},
            "seed of the camera noise generator");
  if (s.reading()) {
    if (c.max_depth_m <= c.min_depth_m) s.fail("max_depth_m", "must exceed min_depth_m");
    if (c.depth_unit_m * 65535.0 < c.max_depth_m) {
      s.fail("depth_unit_m", "65535 counts of it must cover max_depth_m");
    }
    if (c.pose == CameraPoseMode::kLookAt) {
      const Eigen::Vector3d d = vec(c.look_at_base_m) - vec(c.position_base_m);
      if (d.norm() < 1e-6) {
        s.fail("look_at_base_m", "must differ from position_base_m");
      } else if (vec(c.up_base).norm() < 1e-9 ||
                 d.normalized().cross(vec(c.up_base).normalized()).norm() < 1e-6) {
        s.fail("up_base", "must be non-zero and not parallel to the viewing direction");
      }
    }
  }
}

void bind(config::Section& s, SceneConfig& c) {
  s.numbers("platform_size_m", c.platform_size_m, {0.0, 10.0}, "m",
            "x and y size of the platform under the balloon (top at the centre height)");
  s.numbers("room_min_base_m", c.room_min_base_m, {-100.0, 100.0}, "m",
            "lower corner of the room (its floor is z = room_min_base_m[2])");
  s.numbers("room_max_base_m", c.room_max_base_m, {-100.0, 100.0}, "m", "upper corner of the room");
  s.numbers("light_direction_base", c.light_direction_base, {-1e3, 1e3}, "",
            "direction towards the (directional) light");
  s.number("ambient", c.ambient, {0.0, 1.0}, "", "ambient share of the Lambert shading");
  if (s.reading()) {
    for (std::size_t i = 0; i < 3; ++i) {
      if (c.room_max_base_m[i] <= c.room_min_base_m[i]) {
        s.fail("room_max_base_m", "must exceed room_min_base_m on every axis");
        break;
      }
    }
    if (vec(c.light_direction_base).norm() < 1e-9) {
      s.fail("light_direction_base", "must be non-zero");
    }
  }
}

void bind(config::Section& s, RobotConfig& r) {
  s.string("urdf", r.urdf, "URDF of the arm; empty: the repository's target/robot/imp_arm5.urdf",
           true);
  s.enumeration("initial", r.initial, kInitialNames,
                "initial joints: `joints` (initial_joints_rad) or `ik` (tool tip ik_offset_m "
                "above the pole, pointing down)");
  s.number_list("initial_joints_rad", r.initial_joints_rad, 1, kMaxJoints, {-7.0, 7.0}, "rad",
                "initial joint positions when initial = joints (one per joint)");
  s.number("ik_offset_m", r.ik_offset_m, {0.0, 0.5}, "m",
           "initial = ik: height of the tool tip above the pole of the balloon");
  s.number_list("torque_limits_nm", r.torque_limits_nm, 0, kMaxJoints, {0.0, 1e3}, "N·m",
                "saturation of the joint torques in the physics; empty: the URDF's effort limits");
}

void bind(config::Section& s, EmulatedActuator& a) {
  bus::bind(s, a.bus);
  s.number("silent_from_s", a.silent_from_s, {-1.0, 1e6}, "s",
           "the emulated actuator stops replying from this time on (fault tests); negative: "
           "never");
}

void bind(config::Section& s, ActuatorsConfig& a) {
  s.number("reply_latency_s", a.reply_latency_s, {0.0, 1.0}, "s",
           "time from a command frame's arrival to its reply");
  s.number("frame_loss_probability", a.frame_loss_probability, {0.0, 1.0}, "",
           "each command and each reply frame is lost with this probability");
  s.table_array(
      "actuator", a.count, kMaxJoints,
      [&](std::size_t i, config::Section& t) { bind(t, a.actuator[i]); },
      "One entry per joint, in the URDF's joint order: the keys of the target's JointBus "
      "(target/bus/joint_bus.hpp) plus the emulation's own.");
  if (s.reading()) {
    if (a.count == 0) {
      s.fail("actuator", "at least one [[actuator]] is needed");
    } else if (const std::string p = bus::validate(a.joint_bus_config()); !p.empty()) {
      s.fail("actuator", p);
    }
  }
}

void bind(config::Section& s, PhysicsConfig& p) {
  s.number("timestep_s", p.timestep_s, {1e-5, 0.01}, "s", "physics step (1 kHz by default)");
  s.numbers("gravity_m_s2", p.gravity_m_s2, {-100.0, 100.0}, "m/s²", "gravity in the base frame");
  s.boolean("joint_damping", p.joint_damping, "keep the URDF's joint damping");
  s.boolean("joint_friction", p.joint_friction,
            "keep the URDF's joint friction (MuJoCo frictionloss)");
  s.number_list("joint_armature_kg_m2", p.joint_armature_kg_m2, 0, kMaxJoints, {0.0, 1.0},
                "kg·m²",
                "reflected rotor inertia of each joint's servo (rotor inertia × gear ratio², "
                "MuJoCo armature); one entry per joint, or none");
}

void bind(config::Section& s, RunConfig& r) {
  s.number("duration_s", r.duration_s, {0.0, 1e6}, "s", "length of the run");
  s.integer("seed", r.seed, {0, std::numeric_limits<std::int64_t>::max()},
            "seed of everything random except the camera noise (frame loss)");
}

void bind(config::Section& s, Scenario& sc) {
  s.string("name", sc.name, "name of the scenario (logs and progress lines)");
  s.table("run", [&](config::Section& t) { bind(t, sc.run); }, "Length and seed of the run.");
  s.table("physics", [&](config::Section& t) { bind(t, sc.physics); }, "MuJoCo stepping.");
  s.table("object", [&](config::Section& t) { bind(t, sc.object); },
          "The hemispherical balloon and its breathing.");
  s.table("camera", [&](config::Section& t) { bind(t, sc.camera); },
          "The RGB-D camera (OpenCV optical frame, depth registered to colour).");
  s.table("scene", [&](config::Section& t) { bind(t, sc.scene); },
          "Static surroundings: platform, room, light.");
  s.table("robot", [&](config::Section& t) { bind(t, sc.robot); }, "The arm.");
  s.table("actuators", [&](config::Section& t) { bind(t, sc.actuators); },
          "Actuator emulation behind the CAN frame codec.");
}

Scenario load_scenario(const std::string& file) {
  Scenario sc;
  config::load_file(file, [&](config::Section& s) { bind(s, sc); });
  return sc;
}

Scenario load_scenario_string(std::string_view text, std::string_view name,
                              const std::string& base_dir) {
  Scenario sc;
  config::load_string(text, name, [&](config::Section& s) { bind(s, sc); }, base_dir);
  return sc;
}

std::string to_toml(const Scenario& sc) {
  Scenario copy = sc;
  return config::to_toml([&](config::Section& s) { bind(s, copy); });
}

std::string scenario_reference_markdown() {
  Scenario sc;
  return config::to_markdown([&](config::Section& s) { bind(s, sc); });
}

std::string resolved_urdf_path(const RobotConfig& r) {
  return r.urdf.empty() ? std::string(IMP_SIM_DEFAULT_URDF) : r.urdf;
}

}  // namespace imp::sim
