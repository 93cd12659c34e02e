// The target's controller: one object that owns everything the 200 Hz tick needs, and the
// lock-free entry points through which other threads feed it (DESIGN.md section 5).
//
// Configure, then run. The constructor (configuration time: allocates, may throw
// std::invalid_argument naming the key) sizes every buffer once. After that:
//
//   control thread      start(now) once, then tick(now, wake_latency) every period, then
//                       stop(now) once. Real-time safe: no heap, no locks, no exceptions.
//   producer thread     offer_topology(), offer_snapshot() — ONE thread (the DDS reader, the
//                       in-process dry run, the file player). Heavy preparation (validation,
//                       PatchIndex, grids) happens here, off the control thread; the result is
//                       handed over through triple buffers and picked up between ticks.
//   task thread         set_task() — one thread (may be the producer thread).
//   any thread          request_mode(), mode(), producer_counters().
//   telemetry consumer  pop_telemetry() — one non-real-time thread.
//
// The tick:
//   poll JointBus → CAN feedback timeout check → newest topology/snapshot/task (triple buffers)
//   → snapshot age → mode → planner (path point → active triangle → ψ/ζ → offset → frame → Σd)
//   → Σd safety (NaN guard, workspace box, step per tick / blend) → forward kinematics, Jacobian,
//   gravity → stiffness law τ = Jᵀ(h_Δ − K_D v_e) + g(q) → contact-force limit (|K_Pt Δp| along
//   n, by pulling Σd back along n) → torque and torque-rate limits → NaN guard →
//   JointBus::send_torques (FAULT: JointBus::send_damping, kp = 0, τ = 0, kd > 0).
//
// Modes (snapshot age = now − capture time of the newest snapshot of the current session):
//   WAIT_TOPOLOGY  no topology, or no snapshot of its session yet: hold the pose measured at
//                  entry (gravity compensated stiffness).
//   TRACKING       age ≤ stale_after_s: follow the task; path time advances.
//   STALE          stale_after_s < age ≤ hold_after_s: keep mapping on the last snapshot; path
//                  time paused.
//   HOLD           age > hold_after_s: Σd goes (bounded step) to the last surface point plus
//                  hold_offset_m along its normal, orientation kept; path paused.
//   back to TRACKING from STALE / HOLD / WAIT_TOPOLOGY / TEACH: Σd blends towards the plan by at
//                  most blend_step_m and blend_step_rad per tick until it has caught up.
//   TEACH          (requested) gravity compensation plus light damping only; records the tool
//                  path in SCS through the inverse map into a fixed buffer; teach_to_task()
//                  turns it into a task afterwards.
//   FAULT          CAN feedback older than can_timeout_s, a non-finite feedback or torque, a
//                  robot-model error: every joint gets the damping frame (kp = 0, τ = 0,
//                  kd = fault_damping). Latched until request_mode(kClearFault) with fresh
//                  feedback.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "protocol/capacities.hpp"
#include "protocol/snapshot/snapshot_layout.hpp"
#include "shared/geometry/inverse_map.hpp"
#include "shared/geometry/patch_index.hpp"
#include "shared/geometry/surface_map.hpp"
#include "shared/rt/histogram.hpp"
#include "shared/rt/spsc_ring.hpp"
#include "shared/rt/triple_buffer.hpp"
#include "target/bus/joint_bus.hpp"
#include "target/control/joint_friction.hpp"
#include "target/control/planner.hpp"
#include "target/control/stiffness_law.hpp"
#include "target/robot/robot_model.hpp"

namespace imp::config {
class Section;
}

namespace imp::control {

enum class Mode : std::uint8_t { kWaitTopology, kTracking, kStale, kHold, kTeach, kFault };
[[nodiscard]] std::string_view to_string(Mode mode);

/// Requests from other threads, applied at the start of the next tick.
enum class ModeRequest : std::uint8_t {
  kNone = 0,
  kTeach,       ///< enter TEACH (from any mode but FAULT); clears the previous recording
  kTrack,       ///< leave TEACH (or HOLD by request) and resume by the age rules
  kHold,        ///< hold at the safe offset until kTrack (from TRACKING / STALE)
  kClearFault,  ///< leave FAULT if every joint's feedback is fresh
};

/// Why the controller is in FAULT (the first cause is kept).
enum class FaultCause : std::uint8_t {
  kNone = 0,
  kCanTimeout,         ///< a joint's feedback is older than can_timeout_s
  kNonFiniteFeedback,  ///< q or q̇ from the bus is NaN/Inf
  kNonFiniteOutput,    ///< the computed torque was NaN/Inf
  kRobotModel,         ///< kinematics or the stiffness law failed
  kBusSend,            ///< send_torques() failed for bus_send_fault_ticks ticks in a row
};
[[nodiscard]] std::string_view to_string(FaultCause cause);

/// Mode thresholds and the behaviour in each mode. Defaults in one place, the member initialisers.
struct ModeConfig {
  double stale_after_s = 0.15;    ///< snapshot age beyond which TRACKING becomes STALE [s]
  double hold_after_s = 1.0;      ///< … and STALE becomes HOLD [s]
  double hold_offset_m = 0.05;    ///< HOLD: height above the last surface point [m], > 0
  double blend_step_m = 0.0005;   ///< resume blend: largest Σd translation per tick [m]
  double blend_step_rad = 0.005;  ///< resume blend: largest Σd rotation per tick [rad]
  double teach_damping_nm_s_per_rad = 0.05;  ///< TEACH: joint damping on top of gravity [N·m·s/rad]
  std::int64_t teach_record_every = 4;       ///< TEACH: record every n-th tick (4: 50 Hz)
};

/// Safety limits checked on every tick.
struct SafetyConfig {
  std::array<double, 3> workspace_min_m{0.05, -0.25, 0.0};  ///< Σd box, base frame [m]
  std::array<double, 3> workspace_max_m{0.45, 0.30, 0.40};
  double max_step_m = 0.002;            ///< Σd translation per tick, always [m]
  double max_step_rad = 0.02;           ///< Σd rotation per tick, always [rad]
  double contact_force_limit_n = 15.0;  ///< |K_Pt Δp|·n (pressing) bound [N]
  /// Joint torque bound = this fraction of the URDF effort limit (and never above the
  /// actuator's torque limit, which JointBus applies) [-].
  double torque_limit_fraction = 1.0;
  double torque_rate_limit_nm_per_s = 200.0;  ///< |dτ/dt| per joint [N·m/s]
  double can_timeout_s = 0.05;                ///< feedback age that faults [s]
  double fault_damping_nm_s_per_rad = 0.5;    ///< kd of the FAULT damping frames [N·m·s/rad]
  std::int64_t bus_send_fault_ticks = 20;     ///< consecutive failed sends that fault
};

struct ControllerConfig {
  double rate_hz = 200.0;  ///< tick rate: the period dt used by rate limits and path time
  /// TRACKING: damp the tool's velocity relative to the path's (−K_D (v_e − v_d), v_d from
  /// Plan::velocity) rather than its absolute velocity, which trails a moving Σd by K_t⁻¹ K_D v_d.
  bool damp_relative_to_path = true;
  /// TRACKING, while Σd follows the plan: the URDF's joint friction and viscous damping along
  /// the desired joint velocity as feed-forward torques (joint_friction.hpp). `scale` 0: off.
  JointFrictionFeedForward friction_compensation;
  /// Plan on the Phong-curved surface of the snapshot's vertex normals (PlanOptions).
  bool curved_surface = true;
  /// Latency compensation: predict the surface from the snapshot's capture time to the tick,
  /// by at most this long [s], with vertex velocities estimated from consecutive snapshots of
  /// a session (0: off, plan on the snapshot as captured).
  double extrapolate_max_s = 0.1;
  /// Vertex velocities for the prediction while the tool hovers: the slope at the newest
  /// snapshot of a least-squares quadratic in time through the session's last
  /// `velocity_window` snapshots (3..kMaxVelocityWindow; 0: the exponential average below).
  /// Unlike an average it does not lag a steadily changing motion.
  std::int64_t velocity_window = 12;
  /// Weight of the newest snapshot difference in the exponentially averaged vertex velocity
  /// (1: the last difference alone): the estimate used while the planned offset is negative
  /// (the tool pressing) — the surface under the tool then moves partly because of the tool,
  /// and following that motion quickly closes a loop through the dent.
  double velocity_smoothing = 0.15;
  /// The prediction passes from the hovering estimate to the pressing one as the planned offset
  /// falls from this to 0, linearly (0: at once below 0) [m].
  double velocity_pressing_blend_m = 0.005;
  /// A vertex whose snapshot difference is faster than this is a tracking jump, not motion:
  /// the velocity estimate restarts at zero from that snapshot [m/s].
  double max_surface_speed_m_s = 0.5;
  /// Passes of averaging each vertex's snapshot difference with the means of its triangles
  /// before the time average (0: none). Each pass reaches about one edge further: on the dry
  /// run's 1.5 cm mesh six passes cover the patch, on a finer mesh they stay local.
  std::int64_t velocity_spatial_passes = 6;
  ModeConfig modes;
  SafetyConfig safety;
  StiffnessGains gains;  ///< used until a task brings its own (set_task)
};

void bind(config::Section& section, ModeConfig& config);
void bind(config::Section& section, SafetyConfig& config);
/// [controller] keys, with [controller.modes], [controller.safety] and [controller.gains].
void bind(config::Section& section, ControllerConfig& config);
/// Cross-field problems (hold_after ≤ stale_after, empty box, …), empty when fine.
[[nodiscard]] std::string validate(const ControllerConfig& config);

/// Counters of rejected inputs and of limits doing their job. Written by one thread each.
struct TickCounters {
  std::uint64_t ticks = 0;
  std::uint64_t snapshots_used = 0;  ///< new snapshots taken by the control thread
  std::uint64_t topology_swaps = 0;
  std::uint64_t task_swaps = 0;
  std::uint64_t planner_outside = 0;       ///< path point clamped onto the patch rim
  std::uint64_t planner_failures = 0;      ///< non-finite plan: Σd kept
  std::uint64_t desired_non_finite = 0;    ///< Σd rejected by the NaN guard
  std::uint64_t workspace_clamps = 0;      ///< Σd clamped into the workspace box
  std::uint64_t step_limits = 0;           ///< Σd step bounded by max_step (not the blend)
  std::uint64_t contact_force_limits = 0;  ///< Σd pulled back along n by the force bound
  std::uint64_t torque_limits = 0;         ///< ticks with a joint torque clamped
  std::uint64_t torque_rate_limits = 0;    ///< ticks with a joint torque-rate clamped
  std::uint64_t bus_send_failures = 0;     ///< send_*() not ok
  std::uint64_t bus_poll_problems = 0;     ///< poll() not ok
  std::uint64_t teach_samples = 0;
  std::uint64_t teach_dropped = 0;  ///< TEACH samples lost (buffer full, no patch)
  std::uint64_t faults = 0;
};

/// Counters of the producer side (offer_*/set_task), atomics readable from any thread.
struct ProducerCounters {
  std::uint64_t topologies_accepted = 0;
  std::uint64_t topologies_rejected = 0;
  std::uint64_t snapshots_accepted = 0;
  std::uint64_t snapshots_rejected = 0;  ///< invalid, non-finite, decode error, grid overflow
  std::uint64_t snapshots_wrong_session = 0;
  std::uint64_t tasks_accepted = 0;
  std::uint64_t tasks_rejected = 0;
};

/// One tick's record for the non-real-time side (≈ 500 bytes).
struct Telemetry {
  std::int64_t now_ns = 0;
  Mode mode = Mode::kWaitTopology;
  FaultCause fault = FaultCause::kNone;
  bool blending = false;
  double path_time_s = 0.0;
  std::uint64_t session_id = 0;
  std::uint64_t snapshot_sequence = 0;
  std::int64_t snapshot_age_ns = -1;  ///< −1: no snapshot
  geo::TriangleIndex triangle = geo::kNoTriangle;
  geo::Vec2 canonical = geo::Vec2::Zero();           ///< p(t)
  geo::Vec3 planned_position_m = geo::Vec3::Zero();  ///< the planner's Σd
  geo::Vec3 desired_position_m = geo::Vec3::Zero();  ///< Σd after safety (commanded)
  geo::Vec3 desired_velocity_m_s = geo::Vec3::Zero();  ///< ṗ_d the damping is relative to
  std::array<double, 4> desired_quaternion_wxyz{1, 0, 0, 0};
  geo::Vec3 tool_position_m = geo::Vec3::Zero();  ///< measured Σe (forward kinematics)
  std::array<double, 4> tool_quaternion_wxyz{1, 0, 0, 0};
  geo::Vec3 normal = geo::Vec3::UnitZ();  ///< shaded surface normal at the path point
  double offset_m = 0.0;                  ///< the planner's total normal offset d
  bool path_finished = false;             ///< a non-looping path is past its end
  double contact_force_n = 0.0;           ///< estimated |K_Pt Δp|·n, pressing > 0 [N]
  std::uint8_t joint_count = 0;
  std::array<double, proto::kMaxJoints> q_rad{};
  std::array<double, proto::kMaxJoints> tau_nm{};  ///< sent (after limits)
  std::int64_t wake_latency_ns = 0;
  std::int64_t compute_ns = 0;
  TickCounters counters;
};

/// A recorded TEACH sample (SCS, through the inverse map, at the tick's snapshot).
struct TeachSample {
  double t_s = 0.0;          ///< from the first recorded sample
  std::int64_t at_ns = 0;    ///< the tick's time on the controller's clock
  geo::Vec2 uv_scs = geo::Vec2::Zero();
  double offset_m = 0.0;
};

inline constexpr std::size_t kMaxVelocityWindow = 16;  ///< snapshots in the velocity fit
inline constexpr std::size_t kTelemetryCapacity = 1024;  ///< ticks (5 s at 200 Hz)
inline constexpr std::size_t kMaxTeachSamples = proto::kMaxPathSegments;

enum class OfferStatus : std::uint8_t {
  kOk = 0,
  kInvalid,       ///< validation failed (see the message / counters)
  kNoTopology,    ///< a snapshot before any topology
  kWrongSession,  ///< a snapshot of another session than the latest topology
  kIndexFailed,   ///< PatchIndex or grid could not be built (capacities)
};
[[nodiscard]] std::string_view to_string(OfferStatus status);

/// The static memory the controller holds, reported at start-up.
struct Footprint {
  std::size_t controller_bytes = 0;  ///< the object itself (workspaces, rings, teach buffer)
  std::size_t topology_bytes = 0;    ///< 3 topology slots + the producer's copy
  std::size_t snapshot_bytes = 0;    ///< 3 snapshot slots + the producer's velocity estimate
  std::size_t task_bytes = 0;        ///< 3 task slots
  [[nodiscard]] std::size_t total() const {
    return controller_bytes + topology_bytes + snapshot_bytes + task_bytes;
  }
};

class Controller {
 public:
  /// Configuration time. `model` and `joints` must outlive the controller; the joint count of
  /// both must agree. @throws std::invalid_argument naming the problem.
  Controller(const ControllerConfig& config, const robot::RobotModel& model, bus::JointBus& joints);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // ---- control thread (real-time safe) ----

  /// Sends enter-motor-mode and starts the CAN timeout clock at `now_ns`.
  /// @note real-time safe
  void start(std::int64_t now_ns);
  /// One control period at time `now_ns` (the clock of snapshot capture times: CLOCK_MONOTONIC
  /// in real time, the simulation's clock when stepped). `wake_latency_ns` is recorded when ≥ 0.
  /// Returns the mode after the tick. @note real-time safe
  Mode tick(std::int64_t now_ns, std::int64_t wake_latency_ns = -1);
  /// Clean shutdown: damping frames (kp = 0, τ = 0) then exit-motor-mode. @note real-time safe
  void stop(std::int64_t now_ns);

  // ---- producer thread (not real-time) ----

  /// Validates the topology, builds its PatchIndex and SCS grid into a free slot and hands it
  /// over; the control thread swaps it in before its next tick (a new session re-initialises:
  /// WAIT_TOPOLOGY until a snapshot of that session arrives). `error` gets the reason if given.
  OfferStatus offer_topology(const geo::PatchTopology& topology, std::string* error = nullptr);
  /// Validates a state against the latest offered topology, builds its DCS grid and hands it
  /// over. Allocation-free (may be called from a real-time producer too).
  OfferStatus offer_snapshot(const geo::PatchState& state, std::int64_t capture_time_ns,
                             std::uint64_t sequence, std::uint64_t session_id);
  /// Same from a wire snapshot: decodes straight into the slot (header checked).
  OfferStatus offer_snapshot(const proto::snapshot::Snapshot& snapshot);

  // ---- task thread (not real-time) ----

  /// Validates and hands over a task; the path restarts at t = 0 with a blend.
  OfferStatus set_task(const Task& task, std::string* error = nullptr);

  // ---- any thread ----
  void request_mode(ModeRequest request) {
    request_.store(static_cast<std::uint8_t>(request), std::memory_order_release);
  }
  [[nodiscard]] Mode mode() const {
    return static_cast<Mode>(mode_atomic_.load(std::memory_order_acquire));
  }
  [[nodiscard]] ProducerCounters producer_counters() const;

  // ---- telemetry consumer thread ----
  bool pop_telemetry(Telemetry& out) { return telemetry_->pop(out); }
  [[nodiscard]] std::size_t telemetry_dropped() const { return telemetry_->dropped(); }

  // ---- non-real-time, with the control thread not in TEACH ----

  /// The last TEACH recording as an SCS timed polyline task (group, offset profile and gains
  /// from `base`; times from 0). Empty string on success, else why (too few samples …).
  [[nodiscard]] std::string teach_to_task(const Task& base, Task& out) const;
  /// Samples of the last recording (valid while not in TEACH).
  [[nodiscard]] std::size_t teach_sample_count() const {
    return teach_count_.load(std::memory_order_acquire);
  }
  [[nodiscard]] std::span<const TeachSample> teach_samples() const {
    return {teach_->data(), teach_sample_count()};
  }

  // ---- inspection (control thread, or any thread while the loop is stopped) ----
  [[nodiscard]] const rt::Histogram& compute_histogram() const { return compute_hist_; }
  [[nodiscard]] const rt::Histogram& wake_histogram() const { return wake_hist_; }
  [[nodiscard]] const TickCounters& counters() const { return counters_; }
  [[nodiscard]] const Telemetry& last_telemetry() const { return last_; }
  [[nodiscard]] FaultCause fault_cause() const { return fault_; }
  [[nodiscard]] const ControllerConfig& config() const { return config_; }
  [[nodiscard]] Footprint footprint() const;

 private:
  struct TopologySlot {
    geo::PatchTopology topology;
    geo::PatchIndex index;
  };
  struct SnapshotSlot {
    geo::PatchState state;
    geo::TriangleGrid dcs_grid;
    std::uint64_t session_id = 0;
    std::uint64_t sequence = 0;
    std::int64_t capture_time_ns = 0;
    std::array<geo::Vec3, geo::kMaxVertices> velocity{};  ///< per vertex [m/s], base frame
    std::array<geo::Vec3, geo::kMaxVertices> velocity_pressing{};  ///< the average (pressing)
    bool has_velocity = false;  ///< velocity holds an estimate (not the session's first)
    bool valid = false;
  };
  /// The producer's vertex-velocity estimates (ControllerConfig::velocity_window and
  /// velocity_smoothing) from the session's last snapshots, the newest at history[newest].
  struct VelocityEstimate {
    std::array<std::array<geo::Vec3, geo::kMaxVertices>, kMaxVelocityWindow> history{};
    std::array<std::int64_t, kMaxVelocityWindow> history_time_ns{};
    std::size_t history_count = 0;  ///< snapshots held, the newest included
    std::size_t newest = 0;
    std::array<geo::Vec3, geo::kMaxVertices> velocity{};           ///< the fit (hovering)
    std::array<geo::Vec3, geo::kMaxVertices> velocity_pressing{};  ///< the average (pressing)
    std::array<geo::Vec3, geo::kMaxVertices> raw{};     ///< the newest difference, smoothed
    std::array<geo::Vec3, geo::kMaxVertices> fitted{};  ///< the fit's slope, smoothed
    std::array<geo::Vec3, geo::kMaxVertices> sum{};
    std::array<std::uint16_t, geo::kMaxVertices> count{};
    std::uint32_t vertex_count = 0;
    std::uint64_t session_id = 0;
    bool have_velocity = false;
  };
  struct TaskSlot {
    Task task;
    bool valid = false;
  };

  OfferStatus finish_snapshot_offer(SnapshotSlot& slot);
  void estimate_velocity(SnapshotSlot& slot);
  void smooth_over_triangles(std::span<geo::Vec3> field);
  void take_inputs();
  void apply_request(std::int64_t now_ns);
  void update_mode(std::int64_t now_ns);
  void enter_mode(Mode mode);
  void fault(FaultCause cause);
  bool plan_desired(Plan& plan);
  bool limit_desired(const geo::Pose& target, double step_m, double step_rad);
  void set_desired_twist(const Plan& plan);
  void record_teach(std::int64_t now_ns);
  void publish(std::int64_t now_ns, std::int64_t wake_ns, std::int64_t compute_ns);

  ControllerConfig config_;
  const robot::RobotModel& model_;
  bus::JointBus& joints_;
  std::size_t n_ = 0;
  double dt_s_ = 0.005;
  robot::JointVector tau_limit_nm_;

  // handoffs
  rt::TripleBuffer<TopologySlot> topology_buffer_;
  rt::TripleBuffer<SnapshotSlot> snapshot_buffer_;
  rt::TripleBuffer<TaskSlot> task_buffer_;
  // Large buffers live on the heap (allocated once) so that a Controller may sit on a stack.
  std::unique_ptr<rt::SpscRing<Telemetry, kTelemetryCapacity>> telemetry_;
  std::atomic<std::uint8_t> request_{0};
  std::atomic<std::uint8_t> mode_atomic_{0};

  // producer side
  std::unique_ptr<geo::PatchTopology> producer_topology_;
  std::unique_ptr<VelocityEstimate> velocity_estimate_;
  bool producer_has_topology_ = false;
  struct AtomicProducerCounters {
    std::atomic<std::uint64_t> topologies_accepted{0}, topologies_rejected{0},
        snapshots_accepted{0}, snapshots_rejected{0}, snapshots_wrong_session{0}, tasks_accepted{0},
        tasks_rejected{0};
  } producer_;

  // control-thread state
  const TopologySlot* topo_ = nullptr;  // current topology (read slot), null: none
  const SnapshotSlot* snap_ = nullptr;  // current snapshot of topo_'s session, null: none
  const Task* task_ = nullptr;          // current task, null: none (hold)
  Task default_task_;                   // constant "stay at the seed" task when none is set
  robot::RobotWorkspace ws_;
  robot::JointVector q_, qd_, tau_prev_, tau_;
  StiffnessOutput law_;
  PlannerState planner_;
  Plan plan_;
  geo::Pose desired_;  // Σd commanded
  geo::Pose hold_target_;
  geo::Vec3 commanded_position_ = geo::Vec3::Zero();  // Σd position after the force bound
  Vector6 desired_twist_ = Vector6::Zero();           // v_d the damping is relative to
  bool started_ = false;
  bool have_desired_ = false;
  bool have_plan_ = false;
  bool blending_ = false;
  bool teach_started_ = false;
  Mode mode_ = Mode::kWaitTopology;
  Mode mode_before_teach_ = Mode::kWaitTopology;
  bool hold_requested_ = false;
  FaultCause fault_ = FaultCause::kNone;
  double path_time_s_ = 0.0;
  std::int64_t start_ns_ = 0;
  std::int64_t last_tick_ns_ = 0;
  std::int64_t snapshot_age_ns_ = -1;
  std::int64_t bus_fail_streak_ = 0;
  std::int64_t teach_tick_ = 0;
  std::int64_t teach_start_ns_ = 0;
  geo::TriangleIndex teach_hint_ = geo::kNoTriangle;
  geo::InverseMapWorkspace inverse_ws_;
  double contact_force_n_ = 0.0;
  TickCounters counters_;
  rt::Histogram compute_hist_;
  rt::Histogram wake_hist_;
  Telemetry last_;
  std::unique_ptr<std::array<TeachSample, kMaxTeachSamples>> teach_;
  std::atomic<std::size_t> teach_count_{0};
};

}  // namespace imp::control
