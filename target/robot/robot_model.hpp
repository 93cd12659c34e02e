// The arm's kinematic and inertial model, read once from a URDF, and the real-time queries on it.
//
// Configure, then run (DESIGN.md section 3, Pinocchio's Model/Data split):
//   - parse_urdf_file() / parse_urdf_string() build an immutable RobotModel at configuration time
//     (they allocate while parsing and report problems as text naming the file and element; no
//     exceptions);
//   - RobotWorkspace is sized once from the model;
//   - forward_kinematics(), geometric_jacobian() and gravity_torques() write into the workspace,
//     never allocate, never lock and never throw: they are called once per 5 ms control tick.
//
// The model is the chain of joints from a base link (default `base_link`) to a tip link (default
// `tool_tip`, whose frame convention is documented in target/robot/imp_arm5.urdf). Joints are
// revolute (actuated, in chain order) or fixed. Links hanging off the chain through fixed joints
// are lumped into the chain link they are attached to (their mass still loads the joints).
//
// Frames and units: everything is in the robot base frame (the frame of the base link) unless a
// name says otherwise; metres, radians, kilograms, newtons, newton-metres, seconds.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "protocol/capacities.hpp"

namespace imp::robot {

/// Maximum number of actuated (revolute) joints.
inline constexpr std::size_t kMaxJoints = proto::kMaxJoints;
/// Maximum number of joints (revolute and fixed) on the chain from the base link to the tip link.
inline constexpr std::size_t kMaxSegments = 2 * kMaxJoints;
/// Longest joint or link name kept in the model (longer names are a parse error).
inline constexpr std::size_t kMaxNameLength = 63;

/// Joint-space vector (positions [rad], velocities [rad/s], torques [N·m]); fixed capacity.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
/// Geometric Jacobian, 6 × n: rows [linear velocity of the tool origin; angular velocity].
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;
/// A twist [ṗ; ω] or a wrench [f; μ] in the base frame.
using Vector6 = Eigen::Matrix<double, 6, 1>;

/// A fixed-capacity, NUL-terminated name (no heap).
class Name {
 public:
  Name() = default;
  /// Precondition: text.size() <= kMaxNameLength (longer text is cut).
  explicit Name(std::string_view text);
  [[nodiscard]] std::string_view view() const { return std::string_view(chars_.data(), size_); }

 private:
  std::array<char, kMaxNameLength + 1> chars_{};
  std::size_t size_ = 0;
};

enum class JointType : std::uint8_t { kRevolute, kFixed };

/// Mass properties of a link, in the link's own frame.
struct Inertial {
  double mass_kg = 0.0;
  Eigen::Vector3d com_link_m = Eigen::Vector3d::Zero();
  /// Inertia about the centre of mass, axes of the link frame [kg·m²].
  Eigen::Matrix3d inertia_link_kgm2 = Eigen::Matrix3d::Zero();
};

/// URDF <limit>.
struct JointLimits {
  double lower_rad = 0.0;
  double upper_rad = 0.0;
  double effort_nm = 0.0;
  double velocity_rad_s = 0.0;
};

/// URDF <dynamics> (not used by the queries below; exposed for simulation and friction models).
struct JointDynamics {
  double damping_nm_s_per_rad = 0.0;
  double friction_nm = 0.0;
};

/// One joint of the chain and the link it carries.
struct Segment {
  Name joint_name;
  Name link_name;  ///< the joint's child link
  JointType type = JointType::kFixed;
  /// Joint origin: pose of the joint frame in the parent link's frame (URDF <origin xyz rpy>).
  Eigen::Matrix3d R_parent_joint = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_parent_joint_m = Eigen::Vector3d::Zero();
  /// Unit rotation axis in the joint frame (revolute only).
  Eigen::Vector3d axis_joint = Eigen::Vector3d::UnitX();
  /// Index among the actuated joints, or -1 for a fixed joint.
  int joint_index = -1;
  /// The child link's inertial plus everything lumped onto it, in the child link's frame.
  Inertial inertial;
};

/// Immutable after parsing. Joints are numbered 0..num_joints()-1 in chain order from the base.
class RobotModel {
 public:
  [[nodiscard]] std::size_t num_joints() const { return num_joints_; }
  [[nodiscard]] std::size_t num_segments() const { return num_segments_; }
  /// Precondition: i < num_segments().
  [[nodiscard]] const Segment& segment(std::size_t i) const { return segments_[i]; }
  /// Segment index of actuated joint i. Precondition: i < num_joints().
  [[nodiscard]] std::size_t joint_segment(std::size_t i) const { return joint_segment_[i]; }
  [[nodiscard]] std::string_view joint_name(std::size_t i) const {
    return segments_[joint_segment_[i]].joint_name.view();
  }
  /// Index of the actuated joint called `name`, if any.
  [[nodiscard]] std::optional<std::size_t> joint_index(std::string_view name) const;
  /// Segment index whose child link is `name`, if any (the base link has none).
  [[nodiscard]] std::optional<std::size_t> link_segment(std::string_view name) const;
  [[nodiscard]] std::string_view base_link_name() const { return base_link_.view(); }
  [[nodiscard]] std::string_view tip_link_name() const { return tip_link_.view(); }
  /// Source of the model (file name, or the name given to parse_urdf_string).
  [[nodiscard]] std::string_view source_name() const { return source_.view(); }

  // ---- joint-space limits (used by safety) ----
  /// Precondition: i < num_joints().
  [[nodiscard]] const JointLimits& limits(std::size_t i) const { return limits_[i]; }
  [[nodiscard]] const JointDynamics& dynamics(std::size_t i) const { return dynamics_[i]; }
  [[nodiscard]] JointVector lower_limits_rad() const;
  [[nodiscard]] JointVector upper_limits_rad() const;
  [[nodiscard]] JointVector velocity_limits_rad_s() const;
  [[nodiscard]] JointVector effort_limits_nm() const;

  /// Gravity acceleration in the base frame [m/s²]; (0, 0, -9.81) unless configured.
  [[nodiscard]] const Eigen::Vector3d& gravity_base_m_s2() const { return gravity_base_m_s2_; }
  /// Configuration-time setter (e.g. an arm mounted on a wall).
  void set_gravity_base_m_s2(const Eigen::Vector3d& g) { gravity_base_m_s2_ = g; }
  /// Mass carried by the actuated joints (every link after the base) [kg].
  [[nodiscard]] double moving_mass_kg() const;

 private:
  friend struct ModelBuilder;  // the URDF parser (robot_model.cpp)

  Name source_;
  Name base_link_;
  Name tip_link_;
  std::size_t num_segments_ = 0;
  std::size_t num_joints_ = 0;
  std::array<Segment, kMaxSegments> segments_{};
  std::array<std::size_t, kMaxJoints> joint_segment_{};
  std::array<JointLimits, kMaxJoints> limits_{};
  std::array<JointDynamics, kMaxJoints> dynamics_{};
  Eigen::Vector3d gravity_base_m_s2_{0.0, 0.0, -9.81};
};

/// Options of the URDF parser.
struct ParseOptions {
  std::string base_link = "base_link";
  std::string tip_link = "tool_tip";
  Eigen::Vector3d gravity_base_m_s2{0.0, 0.0, -9.81};
};

/// Either a model or a message naming the file, the element and the problem.
struct ParseResult {
  std::optional<RobotModel> model;
  std::string error;
};

/// Reads a URDF file. Configuration time only (allocates). Accepts revolute and fixed joints;
/// any other joint type, a missing or malformed attribute, a broken tree, a tip that is not a
/// descendant of the base or more than kMaxJoints revolute joints is an error.
[[nodiscard]] ParseResult parse_urdf_file(const std::string& path,
                                          const ParseOptions& options = {});
/// Same for URDF text in memory; `source_name` stands for the file name in messages.
[[nodiscard]] ParseResult parse_urdf_string(std::string_view xml,
                                            std::string_view source_name = "<string>",
                                            const ParseOptions& options = {});

enum class RobotStatus : std::uint8_t {
  kOk,
  kWrongSize,    ///< q does not have num_joints() entries
  kNonFinite,    ///< q holds NaN or Inf
  kNotComputed,  ///< forward_kinematics() has not succeeded on this workspace yet
};
[[nodiscard]] std::string_view to_string(RobotStatus status);

/// Everything the queries write, sized once for one model. Reading a field is valid after the
/// function that writes it returned kOk.
struct RobotWorkspace {
  explicit RobotWorkspace(const RobotModel& model);

  JointVector q_rad;  ///< joints of the last successful forward_kinematics()
  /// Pose of each segment's child link frame in the base frame (index = segment index).
  std::array<Eigen::Isometry3d, kMaxSegments> T_base_link;
  /// Per actuated joint: unit axis and the joint frame origin, base frame.
  std::array<Eigen::Vector3d, kMaxJoints> axis_base;
  std::array<Eigen::Vector3d, kMaxJoints> p_joint_base_m;
  /// Pose of the tip link (the tool) in the base frame.
  Eigen::Isometry3d T_base_tool = Eigen::Isometry3d::Identity();
  /// Written by geometric_jacobian(): 6 × n, base frame, at the tool origin.
  Jacobian J_base_tool;
  /// Written by gravity_torques(): joint torques that hold the arm still against gravity [N·m].
  JointVector tau_gravity_nm;

  bool kinematics_valid = false;  ///< set by forward_kinematics(); clears the two below
  bool jacobian_valid = false;    ///< J_base_tool matches q_rad
  bool gravity_valid = false;     ///< tau_gravity_nm matches q_rad
};

/// Forward kinematics: every link frame and the tool pose for joint positions q [rad].
/// On error the workspace is marked invalid and the other queries return kNotComputed.
/// @note real-time safe (no heap, no locks, no exceptions).
[[nodiscard]] RobotStatus forward_kinematics(const RobotModel& model, const JointVector& q_rad,
                                             RobotWorkspace& ws);

/// Geometric Jacobian of the tool origin at the last forward_kinematics() configuration:
/// v_e = [ṗ_tool; ω_tool] = J q̇, base frame. Writes ws.J_base_tool.
/// @note real-time safe.
[[nodiscard]] RobotStatus geometric_jacobian(const RobotModel& model, RobotWorkspace& ws);

/// Gravity torques g(q) (eq. 1, joint space): the torques that balance gravity at the last
/// forward_kinematics() configuration, τ_g = -Σ_links J_com,iᵀ m_i g. Writes ws.tau_gravity_nm.
/// @note real-time safe.
[[nodiscard]] RobotStatus gravity_torques(const RobotModel& model, RobotWorkspace& ws);

/// Gravitational potential energy Σ m_i (-g)·c_i [J] at the last forward_kinematics()
/// configuration (its gradient in q is gravity_torques()); NaN before any kinematics.
/// @note real-time safe.
[[nodiscard]] double gravity_potential_j(const RobotModel& model, const RobotWorkspace& ws);

/// True when every q_i lies in [lower_i + margin, upper_i - margin] (and q has the right size).
/// @note real-time safe.
[[nodiscard]] bool within_position_limits(const RobotModel& model, const JointVector& q_rad,
                                          double margin_rad = 0.0);
/// Clamps q into the position limits in place. Precondition: q has num_joints() entries.
/// @note real-time safe.
void clamp_to_position_limits(const RobotModel& model, JointVector& q_rad);

// ---- configuration-time inverse kinematics -----------------------------------------------------

struct IkOptions {
  int max_iterations = 300;
  /// Stop when the residual (see IkResult) is below this.
  double tolerance = 1e-10;
  /// Initial Levenberg–Marquardt damping λ [-]; adapted while iterating.
  double initial_damping = 1e-2;
  /// Largest joint step per iteration [rad] (trust region).
  double max_step_rad = 0.25;
  /// Keep every iterate inside the joint position limits (projected steps).
  bool respect_joint_limits = true;
};

struct IkResult {
  JointVector q_rad;
  bool converged = false;
  /// sqrt(|p_tool - p_target|² [m²] + angle(z_tool, z_target)² [rad²]).
  double residual = 0.0;
  double position_error_m = 0.0;
  double direction_error_rad = 0.0;
  int iterations = 0;
  bool within_limits = false;
};

/// Damped least squares on the five constraints "tool-tip position = p_target, tool z axis =
/// z_target" (the roll about the tool axis is left free: the arm has 5 joints). Starts from
/// q_seed and uses ws as scratch. Intended for configuration time (initial joints of the
/// simulator, workspace checks); it does not allocate either.
/// Preconditions: z_target non-zero (normalised here); q_seed has num_joints() entries.
[[nodiscard]] IkResult solve_tool_ik(const RobotModel& model,
                                     const Eigen::Vector3d& p_base_target_m,
                                     const Eigen::Vector3d& z_base_target,
                                     const JointVector& q_seed, RobotWorkspace& ws,
                                     const IkOptions& options = {});

}  // namespace imp::robot
