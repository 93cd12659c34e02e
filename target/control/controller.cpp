#include "target/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/LU>

#include "shared/config/config.hpp"
#include "shared/paths/path_builders.hpp"
#include "shared/rt/clock.hpp"
#include "shared/snapshot/snapshot_codec.hpp"

namespace imp::control {

std::string_view to_string(Mode mode) {
  switch (mode) {
    case Mode::kWaitTopology:
      return "WAIT_TOPOLOGY";
    case Mode::kTracking:
      return "TRACKING";
    case Mode::kStale:
      return "STALE";
    case Mode::kHold:
      return "HOLD";
    case Mode::kTeach:
      return "TEACH";
    case Mode::kFault:
      return "FAULT";
  }
  return "?";
}

std::string_view to_string(FaultCause cause) {
  switch (cause) {
    case FaultCause::kNone:
      return "none";
    case FaultCause::kCanTimeout:
      return "can-timeout";
    case FaultCause::kNonFiniteFeedback:
      return "non-finite-feedback";
    case FaultCause::kNonFiniteOutput:
      return "non-finite-output";
    case FaultCause::kRobotModel:
      return "robot-model";
    case FaultCause::kBusSend:
      return "bus-send";
  }
  return "?";
}

std::string_view to_string(OfferStatus status) {
  switch (status) {
    case OfferStatus::kOk:
      return "ok";
    case OfferStatus::kInvalid:
      return "invalid";
    case OfferStatus::kNoTopology:
      return "no-topology";
    case OfferStatus::kWrongSession:
      return "wrong-session";
    case OfferStatus::kIndexFailed:
      return "index-failed";
  }
  return "?";
}

// ---- configuration -------------------------------------------------------------------------

void bind(config::Section& s, ModeConfig& c) {
  s.number("stale_after", c.stale_after_s, {0.001, 60.0}, "s",
           "snapshot age beyond which TRACKING becomes STALE (path paused, last snapshot used)");
  s.number("hold_after", c.hold_after_s, {0.001, 3600.0}, "s",
           "snapshot age beyond which STALE becomes HOLD (Σd moves to the safe offset)");
  s.number("hold_offset", c.hold_offset_m, {0.0, 0.5}, "m",
           "HOLD: height of Σd above the last surface point, along its normal");
  s.number("blend_step", c.blend_step_m, {1e-6, 0.05}, "m",
           "return to TRACKING (and moves to WAIT/HOLD poses): largest Σd translation per tick");
  s.number("blend_step_angle", c.blend_step_rad, {1e-6, 0.5}, "rad",
           "return to TRACKING: largest Σd rotation per tick");
  s.number("teach_damping", c.teach_damping_nm_s_per_rad, {0.0, 10.0}, "N*m*s/rad",
           "TEACH: joint damping added to gravity compensation");
  s.integer("teach_record_every", c.teach_record_every, {1, 1000},
            "TEACH: record the tool every n-th tick");
  if (s.reading() && !(c.hold_after_s > c.stale_after_s))
    s.fail("hold_after", "must be larger than stale_after");
}

void bind(config::Section& s, SafetyConfig& c) {
  s.numbers("workspace_min", c.workspace_min_m, {-5.0, 5.0}, "m",
            "lower corner of the box Σd is clamped into (base frame x, y, z)");
  s.numbers("workspace_max", c.workspace_max_m, {-5.0, 5.0}, "m",
            "upper corner of the box Σd is clamped into (base frame x, y, z)");
  s.number("max_step", c.max_step_m, {1e-6, 0.1}, "m", "largest Σd translation per tick, always");
  s.number("max_step_angle", c.max_step_rad, {1e-6, 1.0}, "rad",
           "largest Σd rotation per tick, always");
  s.number("contact_force_limit", c.contact_force_limit_n, {0.0, 500.0}, "N",
           "bound on the estimated pressing force, K_Pt Δp along the normal; Σd is pulled back "
           "along the normal to respect it");
  s.number("torque_limit_fraction", c.torque_limit_fraction, {0.0, 1.0}, "",
           "joint torque bound as a fraction of the URDF effort limit");
  s.number("torque_rate_limit", c.torque_rate_limit_nm_per_s, {0.0, 1e5}, "N*m/s",
           "largest change of a joint torque per second");
  s.number("can_timeout", c.can_timeout_s, {0.001, 10.0}, "s",
           "CAN feedback age of any joint that triggers FAULT");
  s.number("fault_damping", c.fault_damping_nm_s_per_rad, {0.0, 50.0}, "N*m*s/rad",
           "FAULT: kd of the damping frames (kp = 0, torque = 0)");
  s.integer("bus_send_fault_ticks", c.bus_send_fault_ticks, {1, 100000},
            "consecutive ticks with a failed CAN send that trigger FAULT");
  if (s.reading()) {
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(c.workspace_min_m[i] < c.workspace_max_m[i])) {
        s.fail("workspace_max", "every component must exceed workspace_min's");
        break;
      }
    }
  }
}

void bind(config::Section& s, ControllerConfig& c) {
  s.number("rate", c.rate_hz, {1.0, 10000.0}, "Hz", "control tick rate");
  s.boolean("damp_relative_to_path", c.damp_relative_to_path,
            "TRACKING: damp the tool's velocity relative to the path's, -K_D (v_e - v_d), so a "
            "moving desired pose is followed without lag; false damps the absolute velocity, "
            "-K_D v_e (the desired pose at rest is the same either way)");
  s.number("friction_compensation", c.friction_compensation.scale, {0.0, 2.0}, "",
           "TRACKING: the URDF's joint friction and viscous damping along the desired joint "
           "velocity (damped least squares of J qd = v_d) as feed-forward torques, times this "
           "(1: the model's values; 0: off)");
  s.number("friction_velocity_scale", c.friction_compensation.velocity_scale_rad_s,
           {1e-4, 1.0}, "rad/s",
           "joint speed w0 of the feed-forward friction's tanh(qd / w0): below it the sign of "
           "the friction is smoothed, so a desired motion that stops does not chatter");
  s.boolean("curved_surface", c.curved_surface,
            "plan on the snapshot's surface curved through its vertex normals (Phong "
            "tessellation, shape 1/2), which removes the flat triangles' sagitta; false: the flat "
            "triangles of eq. (7)");
  s.number("extrapolate_max", c.extrapolate_max_s, {0.0, 1.0}, "s",
           "latency compensation: predict the surface from the snapshot's capture time to the "
           "tick, by at most this long, with vertex velocities estimated from consecutive "
           "snapshots (0: off)");
  s.integer("velocity_window", c.velocity_window, {0, static_cast<std::int64_t>(kMaxVelocityWindow)},
            "hovering: vertex velocities from the slope of a least-squares quadratic in time "
            "through the session's last this many snapshots (3..16; 0: the average of "
            "velocity_smoothing, as while pressing)");
  s.number("velocity_smoothing", c.velocity_smoothing, {0.01, 1.0}, "",
           "pressing (planned offset < 0, the surface under the tool moved partly by the tool): "
           "weight of the newest snapshot difference in the exponentially averaged vertex "
           "velocity (1: the last difference alone)");
  s.number("velocity_pressing_blend", c.velocity_pressing_blend_m, {0.0, 0.1}, "m",
           "the prediction passes from the hovering velocity estimate to the pressing one as "
           "the planned offset falls from this to 0, linearly (0: at once below 0)");
  s.integer("velocity_spatial_passes", c.velocity_spatial_passes, {0, 100},
            "passes of averaging each vertex's snapshot difference with the means of its "
            "triangles before the time average (0: none; each pass reaches about one edge "
            "further)");
  s.number("max_surface_speed", c.max_surface_speed_m_s, {0.0, 10.0}, "m/s",
           "a vertex moving faster than this between snapshots is a tracking jump, not motion: "
           "the velocity estimate restarts at zero from that snapshot");
  s.table(
      "modes", [&](config::Section& t) { bind(t, c.modes); },
      "mode thresholds and the behaviour in each mode");
  s.table(
      "safety", [&](config::Section& t) { bind(t, c.safety); }, "limits checked on every tick");
  s.table(
      "gains", [&](config::Section& t) { bind(t, c.gains); },
      "stiffness and damping of the built-in hover task (used until a task is set; every task "
      "carries its own gains, [task.gains] in imp-target)");
}

std::string validate(const ControllerConfig& c) {
  std::ostringstream e;
  if (!(c.rate_hz >= 1.0 && c.rate_hz <= 10000.0))
    e << "controller.rate " << c.rate_hz << " Hz is outside [1, 10000]; ";
  if (!(c.modes.stale_after_s > 0.0)) e << "controller.modes.stale_after must be > 0; ";
  if (!(c.modes.hold_after_s > c.modes.stale_after_s))
    e << "controller.modes.hold_after must exceed stale_after; ";
  if (!(c.modes.hold_offset_m >= 0.0)) e << "controller.modes.hold_offset must be >= 0; ";
  if (!(c.modes.blend_step_m > 0.0) || !(c.modes.blend_step_rad > 0.0))
    e << "controller.modes.blend_step/blend_step_angle must be > 0; ";
  if (c.modes.teach_record_every < 1) e << "controller.modes.teach_record_every must be >= 1; ";
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(c.safety.workspace_min_m[i] < c.safety.workspace_max_m[i])) {
      e << "controller.safety.workspace_min must be below workspace_max on every axis; ";
      break;
    }
  }
  if (!(c.safety.max_step_m > 0.0) || !(c.safety.max_step_rad > 0.0))
    e << "controller.safety.max_step/max_step_angle must be > 0; ";
  if (!(c.safety.contact_force_limit_n >= 0.0))
    e << "controller.safety.contact_force_limit must be >= 0; ";
  if (!(c.safety.torque_limit_fraction >= 0.0 && c.safety.torque_limit_fraction <= 1.0))
    e << "controller.safety.torque_limit_fraction must be in [0, 1]; ";
  if (!(c.safety.torque_rate_limit_nm_per_s >= 0.0))
    e << "controller.safety.torque_rate_limit must be >= 0; ";
  if (!(c.safety.can_timeout_s > 0.0)) e << "controller.safety.can_timeout must be > 0; ";
  if (!(c.safety.fault_damping_nm_s_per_rad >= 0.0))
    e << "controller.safety.fault_damping must be >= 0; ";
  if (c.safety.bus_send_fault_ticks < 1)
    e << "controller.safety.bus_send_fault_ticks must be >= 1; ";
  if (!gains_valid(c.gains)) e << "controller.gains: a gain is negative or not finite; ";
  if (!(c.friction_compensation.scale >= 0.0 && c.friction_compensation.scale <= 2.0))
    e << "controller.friction_compensation must be in [0, 2]; ";
  if (!(c.friction_compensation.velocity_scale_rad_s >= 1e-4 &&
        c.friction_compensation.velocity_scale_rad_s <= 1.0))
    e << "controller.friction_velocity_scale must be in [1e-4, 1] rad/s; ";
  if (!(c.extrapolate_max_s >= 0.0 && c.extrapolate_max_s <= 1.0))
    e << "controller.extrapolate_max must be in [0, 1] s; ";
  if (!(c.velocity_smoothing > 0.0 && c.velocity_smoothing <= 1.0))
    e << "controller.velocity_smoothing must be in (0, 1]; ";
  if (!(c.velocity_pressing_blend_m >= 0.0 && c.velocity_pressing_blend_m <= 0.1))
    e << "controller.velocity_pressing_blend must be in [0, 0.1] m; ";
  if (c.velocity_window != 0 &&
      (c.velocity_window < 3 || c.velocity_window > static_cast<std::int64_t>(kMaxVelocityWindow)))
    e << "controller.velocity_window must be 0 or in [3, " << kMaxVelocityWindow << "]; ";
  if (!(c.max_surface_speed_m_s >= 0.0 && std::isfinite(c.max_surface_speed_m_s)))
    e << "controller.max_surface_speed must be >= 0; ";
  if (c.velocity_spatial_passes < 0 || c.velocity_spatial_passes > 100)
    e << "controller.velocity_spatial_passes must be in [0, 100]; ";
  return e.str();
}

// ---- construction --------------------------------------------------------------------------

namespace {

std::array<double, 4> quaternion_wxyz(const geo::Mat3& R) {
  const Eigen::Quaterniond q(R);
  return {q.w(), q.x(), q.y(), q.z()};
}

bool pose_finite(const geo::Pose& p) {
  return p.position.allFinite() && p.rotation.allFinite();
}

}  // namespace

Controller::Controller(const ControllerConfig& config, const robot::RobotModel& model,
                       bus::JointBus& joints)
    : config_(config), model_(model), joints_(joints), ws_(model) {
  if (const std::string e = validate(config); !e.empty()) throw std::invalid_argument(e);
  n_ = model.num_joints();
  if (n_ == 0 || joints.joint_count() != n_) {
    throw std::invalid_argument("controller: the robot model has " + std::to_string(n_) +
                                " joints but the joint bus has " +
                                std::to_string(joints.joint_count()) + " actuators");
  }
  dt_s_ = 1.0 / config.rate_hz;
  tau_limit_nm_ = model.effort_limits_nm() * config.safety.torque_limit_fraction;
  q_ = robot::JointVector::Zero(static_cast<Eigen::Index>(n_));
  qd_ = q_;
  tau_ = q_;
  tau_prev_ = q_;
  law_.tau_nm = q_;
  law_.tau_gravity_nm = q_;
  producer_topology_ = std::make_unique<geo::PatchTopology>();
  velocity_estimate_ = std::make_unique<VelocityEstimate>();
  telemetry_ = std::make_unique<rt::SpscRing<Telemetry, kTelemetryCapacity>>();
  teach_ = std::make_unique<std::array<TeachSample, kMaxTeachSamples>>();

  // No task yet: hover over the seed (canonical origin) at the hold offset.
  default_task_.path.segment_count = 1;
  default_task_.path.loop = false;
  default_task_.path.duration_s = 1.0;
  default_task_.path.segments[0] = paths::Segment{};
  default_task_.path.segments[0].duration_s = 1.0;
  default_task_.space = geo::Space::kScs;
  default_task_.offset = paths::OffsetProfile{};
  default_task_.offset.start_m = config.modes.hold_offset_m;
  default_task_.offset.max_m = std::max(default_task_.offset.max_m, config.modes.hold_offset_m);
  default_task_.gains = config.gains;
  task_ = &default_task_;
}

Controller::~Controller() = default;

Footprint Controller::footprint() const {
  Footprint f;
  f.controller_bytes = sizeof(Controller) + sizeof(*telemetry_) + sizeof(*teach_);
  f.topology_bytes = 3 * sizeof(TopologySlot) + sizeof(geo::PatchTopology);
  f.snapshot_bytes = 3 * sizeof(SnapshotSlot) + sizeof(*velocity_estimate_);
  f.task_bytes = 3 * sizeof(TaskSlot);
  return f;
}

ProducerCounters Controller::producer_counters() const {
  ProducerCounters c;
  c.topologies_accepted = producer_.topologies_accepted.load(std::memory_order_relaxed);
  c.topologies_rejected = producer_.topologies_rejected.load(std::memory_order_relaxed);
  c.snapshots_accepted = producer_.snapshots_accepted.load(std::memory_order_relaxed);
  c.snapshots_rejected = producer_.snapshots_rejected.load(std::memory_order_relaxed);
  c.snapshots_wrong_session = producer_.snapshots_wrong_session.load(std::memory_order_relaxed);
  c.tasks_accepted = producer_.tasks_accepted.load(std::memory_order_relaxed);
  c.tasks_rejected = producer_.tasks_rejected.load(std::memory_order_relaxed);
  return c;
}

// ---- producer side -------------------------------------------------------------------------

OfferStatus Controller::offer_topology(const geo::PatchTopology& topology, std::string* error) {
  const geo::Validation v = geo::validate_topology(topology);
  if (!v.ok()) {
    producer_.topologies_rejected.fetch_add(1, std::memory_order_relaxed);
    if (error) {
      *error = "topology of session " + std::to_string(topology.session_id) +
               " rejected: " + std::string(geo::to_string(v.error)) + " at element " +
               std::to_string(v.element);
    }
    return OfferStatus::kInvalid;
  }
  TopologySlot& slot = topology_buffer_.write_slot();
  slot.topology = topology;
  if (geo::build_patch_index(slot.topology, slot.index) != geo::IndexError::kOk) {
    producer_.topologies_rejected.fetch_add(1, std::memory_order_relaxed);
    if (error)
      *error = "topology of session " + std::to_string(topology.session_id) +
               ": the patch index exceeds its capacities";
    return OfferStatus::kIndexFailed;
  }
  *producer_topology_ = topology;
  producer_has_topology_ = true;
  topology_buffer_.publish();
  producer_.topologies_accepted.fetch_add(1, std::memory_order_relaxed);
  return OfferStatus::kOk;
}

OfferStatus Controller::finish_snapshot_offer(SnapshotSlot& slot) {
  if (!producer_has_topology_) {
    producer_.snapshots_rejected.fetch_add(1, std::memory_order_relaxed);
    return OfferStatus::kNoTopology;
  }
  if (slot.session_id != producer_topology_->session_id) {
    producer_.snapshots_wrong_session.fetch_add(1, std::memory_order_relaxed);
    return OfferStatus::kWrongSession;
  }
  if (!geo::validate_state(*producer_topology_, slot.state).ok()) {
    producer_.snapshots_rejected.fetch_add(1, std::memory_order_relaxed);
    return OfferStatus::kInvalid;
  }
  if (geo::build_triangle_grid(*producer_topology_, slot.state.uv_dcs.data(), slot.dcs_grid) !=
      geo::IndexError::kOk) {
    producer_.snapshots_rejected.fetch_add(1, std::memory_order_relaxed);
    return OfferStatus::kIndexFailed;
  }
  estimate_velocity(slot);
  slot.valid = true;
  snapshot_buffer_.publish();
  producer_.snapshots_accepted.fetch_add(1, std::memory_order_relaxed);
  return OfferStatus::kOk;
}

namespace {

/// Weights w_k with Σ w_k x(t_k) = the slope at t = 0 of the least-squares quadratic through
/// (t_k, x(t_k)), t_k ≤ 0 [s]; a straight line for two points. False when the times do not
/// determine it.
bool slope_weights(std::span<const double> t, std::span<double> w) {
  const std::size_t m = t.size();
  if (m == 2) {
    const double dt = t[1] - t[0];
    if (!(std::abs(dt) > 0.0)) return false;
    w[0] = -1.0 / dt;
    w[1] = 1.0 / dt;
    return true;
  }
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < m; ++k) {
    const Eigen::Vector3d a(1.0, t[k], t[k] * t[k]);
    ata += a * a.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  if (lu.rank() < 3) return false;
  // The slope at 0 is the coefficient of t: row 1 of (AᵀA)⁻¹Aᵀ.
  const Eigen::Vector3d row = lu.solve(Eigen::Vector3d::UnitY());
  for (std::size_t k = 0; k < m; ++k) w[k] = row.dot(Eigen::Vector3d(1.0, t[k], t[k] * t[k]));
  return true;
}

}  // namespace

void Controller::smooth_over_triangles(std::span<geo::Vec3> field) {
  // Deformation is smooth across the surface, tracking noise much less so: average each
  // vertex's value with the mean of every triangle it belongs to.
  VelocityEstimate& e = *velocity_estimate_;
  const geo::PatchTopology& topo = *producer_topology_;
  const std::size_t n = field.size();
  for (std::int64_t pass = 0; pass < config_.velocity_spatial_passes; ++pass) {
    std::fill_n(e.sum.begin(), n, geo::Vec3::Zero());
    std::fill_n(e.count.begin(), n, std::uint16_t{0});
    for (std::uint32_t k = 0; k < topo.triangle_count; ++k) {
      const geo::Triangle& t = topo.triangles[k];
      const geo::Vec3 mean = (field[t[0]] + field[t[1]] + field[t[2]]) / 3.0;
      for (const auto vi : t) {
        e.sum[vi] += mean;
        ++e.count[vi];
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (e.count[i] > 0) field[i] = e.sum[i] / static_cast<double>(e.count[i]);
  }
}

void Controller::estimate_velocity(SnapshotSlot& slot) {
  VelocityEstimate& e = *velocity_estimate_;
  const std::uint32_t n = slot.state.vertex_count;
  const std::size_t window = static_cast<std::size_t>(config_.velocity_window);
  const std::size_t capacity = std::max<std::size_t>(window, 2);
  const auto& previous = e.history[e.newest];
  const double dt_s =
      1e-9 * static_cast<double>(slot.capture_time_ns - e.history_time_ns[e.newest]);
  // A new session, another vertex count, time going backwards or a gap that made the target
  // STALE: start over from this snapshot.
  bool continues = e.history_count > 0 && e.session_id == slot.session_id &&
                   e.vertex_count == n && dt_s > 0.0 && dt_s <= config_.modes.stale_after_s;
  if (continues) {
    // A vertex faster than max_surface_speed is a tracking jump, not motion: start over too.
    const double v_max = config_.max_surface_speed_m_s;
    for (std::uint32_t i = 0; i < n && continues; ++i) {
      e.raw[i] = (slot.state.position[i] - previous[i]) / dt_s;
      continues = e.raw[i].norm() <= v_max;
    }
  }
  // The snapshot joins the history (the oldest leaves a full window).
  e.newest = continues ? (e.newest + 1) % capacity : 0;
  e.history_count = continues ? std::min(e.history_count + 1, capacity) : 1;
  std::copy_n(slot.state.position.begin(), n, e.history[e.newest].begin());
  e.history_time_ns[e.newest] = slot.capture_time_ns;
  if (continues) {
    smooth_over_triangles(std::span(e.raw.data(), n));
    const double w = config_.velocity_smoothing;
    for (std::uint32_t i = 0; i < n; ++i) {
      e.velocity_pressing[i] =
          e.have_velocity ? (w * e.raw[i] + (1.0 - w) * e.velocity_pressing[i]).eval() : e.raw[i];
    }
    // Hovering: the slope of the fit through the history, or the average.
    // The history oldest first: its slots and capture times relative to this snapshot's.
    std::array<std::size_t, kMaxVelocityWindow> at{};
    std::array<double, kMaxVelocityWindow> t{};
    std::array<double, kMaxVelocityWindow> weight{};
    const std::size_t m = e.history_count;
    for (std::size_t k = 0; k < m; ++k) {
      at[k] = (e.newest + capacity - (m - 1 - k)) % capacity;
      t[k] = 1e-9 * static_cast<double>(e.history_time_ns[at[k]] - slot.capture_time_ns);
    }
    if (window == 0 || m < 3 || !slope_weights(std::span(t.data(), m), std::span(weight.data(), m))) {
      std::copy_n(window == 0 ? e.velocity_pressing.begin() : e.raw.begin(), n,
                  e.velocity.begin());
    } else {
      for (std::uint32_t i = 0; i < n; ++i) {
        geo::Vec3 v = geo::Vec3::Zero();
        for (std::size_t k = 0; k < m; ++k) v += weight[k] * e.history[at[k]][i];
        e.fitted[i] = v;
      }
      smooth_over_triangles(std::span(e.fitted.data(), n));
      // The fit along the vertex normal, the average along the surface: a depth cloud fixes
      // where the surface is, much less where on it a material point is, so the tangential
      // motion is the noisier estimate and keeps the average's heavier smoothing.
      for (std::uint32_t i = 0; i < n; ++i) {
        const geo::Vec3& nv = slot.state.normal[i];
        const geo::Vec3& avg = e.velocity_pressing[i];
        e.velocity[i] = nv * nv.dot(e.fitted[i]) + (avg - nv * nv.dot(avg));
      }
    }
  } else {
    std::fill_n(e.velocity.begin(), n, geo::Vec3::Zero());
    std::fill_n(e.velocity_pressing.begin(), n, geo::Vec3::Zero());
  }
  e.have_velocity = continues;
  e.vertex_count = n;
  e.session_id = slot.session_id;
  std::copy_n(e.velocity.begin(), n, slot.velocity.begin());
  std::copy_n(e.velocity_pressing.begin(), n, slot.velocity_pressing.begin());
  slot.has_velocity = continues;
}

OfferStatus Controller::offer_snapshot(const geo::PatchState& state, std::int64_t capture_time_ns,
                                       std::uint64_t sequence, std::uint64_t session_id) {
  SnapshotSlot& slot = snapshot_buffer_.write_slot();
  slot.valid = false;
  const std::size_t n = std::min<std::size_t>(state.vertex_count, geo::kMaxVertices);
  slot.state.vertex_count = state.vertex_count;
  std::copy_n(state.position.begin(), n, slot.state.position.begin());
  std::copy_n(state.normal.begin(), n, slot.state.normal.begin());
  std::copy_n(state.uv_dcs.begin(), n, slot.state.uv_dcs.begin());
  slot.session_id = session_id;
  slot.sequence = sequence;
  slot.capture_time_ns = capture_time_ns;
  return finish_snapshot_offer(slot);
}

OfferStatus Controller::offer_snapshot(const proto::snapshot::Snapshot& snapshot) {
  SnapshotSlot& slot = snapshot_buffer_.write_slot();
  slot.valid = false;
  if (snapshot::decode(snapshot, slot.state) != snapshot::CodecStatus::kOk) {
    producer_.snapshots_rejected.fetch_add(1, std::memory_order_relaxed);
    return OfferStatus::kInvalid;
  }
  slot.session_id = snapshot.header.session_id;
  slot.sequence = snapshot.header.sequence;
  slot.capture_time_ns = snapshot.header.capture_time_ns;
  return finish_snapshot_offer(slot);
}

OfferStatus Controller::set_task(const Task& task, std::string* error) {
  const std::string problem = validate(task);
  if (!problem.empty()) {
    producer_.tasks_rejected.fetch_add(1, std::memory_order_relaxed);
    if (error) *error = problem;
    return OfferStatus::kInvalid;
  }
  TaskSlot& slot = task_buffer_.write_slot();
  slot.task = task;
  slot.valid = true;
  task_buffer_.publish();
  producer_.tasks_accepted.fetch_add(1, std::memory_order_relaxed);
  return OfferStatus::kOk;
}

// ---- control thread ------------------------------------------------------------------------

void Controller::start(std::int64_t now_ns) {
  start_ns_ = now_ns;
  last_tick_ns_ = now_ns;
  started_ = true;
  if (!joints_.enter_motor_mode().ok()) ++counters_.bus_send_failures;
}

void Controller::stop(std::int64_t now_ns) {
  (void)now_ns;
  if (!joints_.send_damping(config_.safety.fault_damping_nm_s_per_rad).ok())
    ++counters_.bus_send_failures;
  if (!joints_.exit_motor_mode().ok()) ++counters_.bus_send_failures;
  tau_prev_.setZero();
}

void Controller::enter_mode(Mode mode) {
  if (mode == mode_) return;
  const Mode from = mode_;
  mode_ = mode;
  switch (mode) {
    case Mode::kTracking:
      blending_ = true;
      break;
    case Mode::kHold:
      if (have_plan_) {
        hold_target_.position =
            plan_.surface_point +
            std::max(plan_.offset_m, config_.modes.hold_offset_m) * plan_.normal;
        hold_target_.rotation = desired_.rotation;
      } else {
        hold_target_ = desired_;
      }
      break;
    case Mode::kWaitTopology:
      hold_target_ = desired_;
      break;
    case Mode::kTeach:
      mode_before_teach_ = from;
      teach_count_.store(0, std::memory_order_release);
      teach_tick_ = 0;
      teach_hint_ = geo::kNoTriangle;
      teach_started_ = false;
      break;
    case Mode::kStale:
    case Mode::kFault:
      break;
  }
}

void Controller::fault(FaultCause cause) {
  if (mode_ == Mode::kFault) return;
  fault_ = cause;
  ++counters_.faults;
  enter_mode(Mode::kFault);
}

void Controller::apply_request(std::int64_t now_ns) {
  const auto req = static_cast<ModeRequest>(
      request_.exchange(static_cast<std::uint8_t>(ModeRequest::kNone), std::memory_order_acq_rel));
  switch (req) {
    case ModeRequest::kNone:
      break;
    case ModeRequest::kTeach:
      if (mode_ != Mode::kFault) enter_mode(Mode::kTeach);
      break;
    case ModeRequest::kTrack:
      hold_requested_ = false;
      if (mode_ == Mode::kTeach) {
        mode_ = Mode::kWaitTopology;  // the age rules pick the mode below; Σd starts at Σe
        have_desired_ = false;
      }
      break;
    case ModeRequest::kHold:
      hold_requested_ = true;
      break;
    case ModeRequest::kClearFault:
      if (mode_ == Mode::kFault &&
          joints_.max_feedback_age_ns(now_ns) <= rt::s_to_ns(config_.safety.can_timeout_s)) {
        fault_ = FaultCause::kNone;
        mode_ = Mode::kWaitTopology;
        have_desired_ = false;
        bus_fail_streak_ = 0;
        tau_prev_.setZero();
      }
      break;
  }
}

void Controller::take_inputs() {
  if (topology_buffer_.update()) {
    topo_ = &topology_buffer_.read_slot();
    ++counters_.topology_swaps;
    planner_.hint = geo::kNoTriangle;
    teach_hint_ = geo::kNoTriangle;
    have_plan_ = false;
  }
  const bool fresh = snapshot_buffer_.update();
  const SnapshotSlot& s = snapshot_buffer_.read_slot();
  const bool matches = topo_ != nullptr && s.valid && s.session_id == topo_->topology.session_id;
  snap_ = matches ? &s : nullptr;
  if (fresh && matches) ++counters_.snapshots_used;
  if (task_buffer_.update()) {
    const TaskSlot& t = task_buffer_.read_slot();
    if (t.valid) {
      task_ = &t.task;
      path_time_s_ = 0.0;
      planner_.cursor = {};
      blending_ = true;
      ++counters_.task_swaps;
    }
  }
}

void Controller::update_mode(std::int64_t now_ns) {
  snapshot_age_ns_ = snap_ != nullptr ? now_ns - snap_->capture_time_ns : -1;
  if (mode_ == Mode::kTeach || mode_ == Mode::kFault) return;
  Mode target;
  if (snap_ == nullptr) {
    target = Mode::kWaitTopology;
  } else if (snapshot_age_ns_ > rt::s_to_ns(config_.modes.hold_after_s) || hold_requested_) {
    target = Mode::kHold;
  } else if (snapshot_age_ns_ > rt::s_to_ns(config_.modes.stale_after_s)) {
    target = Mode::kStale;
  } else {
    target = Mode::kTracking;
  }
  enter_mode(target);
}

bool Controller::plan_desired(Plan& plan_out) {
  if (topo_ == nullptr || snap_ == nullptr || task_ == nullptr) return false;
  const geo::PatchView view{&topo_->topology, &topo_->index, &snap_->state, &snap_->dcs_grid};
  PlanOptions options;
  options.curved_surface = config_.curved_surface;
  if (config_.extrapolate_max_s > 0.0 && snap_->has_velocity) {
    options.vertex_velocity = snap_->velocity.data();
    options.vertex_velocity_pressing = snap_->velocity_pressing.data();
    options.pressing_blend_m = config_.velocity_pressing_blend_m;
    options.extrapolate_s =
        std::clamp(1e-9 * static_cast<double>(snapshot_age_ns_), 0.0, config_.extrapolate_max_s);
  }
  const PlanStatus st = plan(view, *task_, path_time_s_, planner_, plan_out, options);
  if (st == PlanStatus::kOutsidePatch) ++counters_.planner_outside;
  if (st != PlanStatus::kOk && st != PlanStatus::kOutsidePatch) {
    ++counters_.planner_failures;
    return false;
  }
  return true;
}

bool Controller::limit_desired(const geo::Pose& target_in, double step_m, double step_rad) {
  geo::Pose target = target_in;
  if (!pose_finite(target)) {
    ++counters_.desired_non_finite;
    return false;  // keep Σd
  }
  bool clamped = false;
  for (Eigen::Index i = 0; i < 3; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double c = std::clamp(target.position[i], config_.safety.workspace_min_m[u],
                                config_.safety.workspace_max_m[u]);
    if (c != target.position[i]) clamped = true;
    target.position[i] = c;
  }
  if (clamped) ++counters_.workspace_clamps;

  const bool safety_only = !blending_ && (mode_ == Mode::kTracking || mode_ == Mode::kStale);
  bool limited = false;
  const geo::Vec3 d = target.position - desired_.position;
  const double dist = d.norm();
  if (dist > step_m) {
    desired_.position += d * (step_m / dist);
    limited = true;
  } else {
    desired_.position = target.position;
  }
  const Eigen::AngleAxisd rel(geo::Mat3(desired_.rotation.transpose() * target.rotation));
  if (rel.angle() > step_rad) {
    desired_.rotation =
        desired_.rotation * Eigen::AngleAxisd(step_rad, rel.axis()).toRotationMatrix();
    desired_.rotation = Eigen::Quaterniond(desired_.rotation).normalized().toRotationMatrix();
    limited = true;
  } else {
    desired_.rotation = target.rotation;
  }
  if (limited && safety_only) ++counters_.step_limits;
  if (blending_ && !limited && mode_ == Mode::kTracking) blending_ = false;
  return !limited && !clamped;
}

void Controller::set_desired_twist(const Plan& plan) {
  // Bounded by the fastest Σd the step limits let through, so a sliver of a canonical triangle
  // cannot turn into a large damping force.
  const double v_max = config_.safety.max_step_m / dt_s_;
  const double w_max = config_.safety.max_step_rad / dt_s_;
  const double v = plan.velocity.norm();
  const double w = plan.angular_velocity.norm();
  desired_twist_.head<3>() = v > v_max ? (plan.velocity * (v_max / v)).eval() : plan.velocity;
  desired_twist_.tail<3>() =
      w > w_max ? (plan.angular_velocity * (w_max / w)).eval() : plan.angular_velocity;
}

void Controller::record_teach(std::int64_t now_ns) {
  if (teach_tick_++ % config_.modes.teach_record_every != 0) return;
  if (topo_ == nullptr || snap_ == nullptr) {
    ++counters_.teach_dropped;
    return;
  }
  const std::size_t count = teach_count_.load(std::memory_order_relaxed);
  if (count >= kMaxTeachSamples) {
    ++counters_.teach_dropped;
    return;
  }
  const geo::PatchView view{&topo_->topology, &topo_->index, &snap_->state, &snap_->dcs_grid};
  const geo::InverseResult r =
      geo::invert_surface_point(view, ws_.T_base_tool.translation(), teach_hint_, inverse_ws_);
  if (!r.ok) {
    ++counters_.teach_dropped;
    return;
  }
  teach_hint_ = r.triangle;
  if (!teach_started_) {
    teach_started_ = true;
    teach_start_ns_ = now_ns;
  }
  (*teach_)[count] = TeachSample{rt::ns_to_s(now_ns - teach_start_ns_), now_ns, r.uv_scs, r.offset_m};
  teach_count_.store(count + 1, std::memory_order_release);
  ++counters_.teach_samples;
}

Mode Controller::tick(std::int64_t now_ns, std::int64_t wake_latency_ns) {
  const std::int64_t t0 = rt::monotonic_ns();
  if (!started_) start(now_ns);
  ++counters_.ticks;
  const double elapsed_s = std::clamp(rt::ns_to_s(now_ns - last_tick_ns_), 0.0, 2.0 * dt_s_);
  last_tick_ns_ = now_ns;

  apply_request(now_ns);
  if (!joints_.poll(now_ns).ok()) ++counters_.bus_poll_problems;
  take_inputs();

  // CAN feedback: a start-up grace of can_timeout for the first replies, then the timeout.
  const std::int64_t timeout_ns = rt::s_to_ns(config_.safety.can_timeout_s);
  const std::int64_t age_ns = joints_.max_feedback_age_ns(now_ns);
  bool feedback_ready = age_ns <= timeout_ns;
  if (!feedback_ready && (age_ns != bus::JointBus::kNeverNs || now_ns - start_ns_ > timeout_ns)) {
    fault(FaultCause::kCanTimeout);
  }
  if (feedback_ready) {
    for (std::size_t j = 0; j < n_; ++j) {
      const bus::JointFeedback& f = joints_.feedback(j);
      q_[static_cast<Eigen::Index>(j)] = f.q_rad;
      qd_[static_cast<Eigen::Index>(j)] = f.qd_rad_s;
    }
    if (!q_.allFinite() || !qd_.allFinite()) {
      fault(FaultCause::kNonFiniteFeedback);
      feedback_ready = false;
    }
  }
  if (feedback_ready && mode_ != Mode::kFault) {
    if (robot::forward_kinematics(model_, q_, ws_) != robot::RobotStatus::kOk ||
        robot::geometric_jacobian(model_, ws_) != robot::RobotStatus::kOk ||
        robot::gravity_torques(model_, ws_) != robot::RobotStatus::kOk) {
      fault(FaultCause::kRobotModel);
    }
  }

  desired_twist_.setZero();
  if (mode_ == Mode::kFault || !feedback_ready) {
    // FAULT, or no feedback yet: the damping frame (kp = 0, τ = 0, kd > 0) on every joint.
    if (!joints_.send_damping(config_.safety.fault_damping_nm_s_per_rad).ok())
      ++counters_.bus_send_failures;
    tau_.setZero();
    tau_prev_.setZero();
    contact_force_n_ = 0.0;
    publish(now_ns, wake_latency_ns, rt::monotonic_ns() - t0);
    return mode_;
  }

  update_mode(now_ns);

  geo::Pose tool;
  tool.position = ws_.T_base_tool.translation();
  tool.rotation = ws_.T_base_tool.rotation();
  if (!have_desired_ || mode_ == Mode::kTeach) {
    desired_ = tool;
    hold_target_ = tool;
    have_desired_ = true;
    blending_ = true;
  }

  const StiffnessGains& gains = task_ != nullptr ? task_->gains : config_.gains;
  LawStatus law = LawStatus::kOk;
  if (mode_ == Mode::kTeach) {
    tau_ = ws_.tau_gravity_nm - config_.modes.teach_damping_nm_s_per_rad * qd_;
    contact_force_n_ = 0.0;
    record_teach(now_ns);
  } else {
    // Σd by mode, and the twist v_d the damping is relative to: the path's, while Σd follows it
    // unhindered (not blending, not step-limited, not clamped); at rest otherwise.
    switch (mode_) {
      case Mode::kTracking:
        path_time_s_ += elapsed_s;
        [[fallthrough]];
      case Mode::kStale:
        if (plan_desired(plan_)) {
          have_plan_ = true;
          const bool follow = !blending_ && mode_ == Mode::kTracking;
          const bool reached =
              limit_desired(plan_.desired,
                            blending_ ? config_.modes.blend_step_m : config_.safety.max_step_m,
                            blending_ ? config_.modes.blend_step_rad : config_.safety.max_step_rad);
          if (follow && reached && config_.damp_relative_to_path) set_desired_twist(plan_);
        }
        break;
      case Mode::kHold:
      case Mode::kWaitTopology:
        limit_desired(hold_target_, config_.modes.blend_step_m, config_.modes.blend_step_rad);
        break;
      case Mode::kTeach:
      case Mode::kFault:
        break;
    }

    // Contact-force bound: the spring's push along −n, |K_Pt Δp|·n ≤ limit.
    Eigen::Isometry3d T_d = Eigen::Isometry3d::Identity();
    T_d.linear() = desired_.rotation;
    geo::Vec3 p_d = desired_.position;
    const geo::Vec3 n = -desired_.rotation.col(2);
    const geo::Mat3 K = desired_.rotation * gains.k_translation_n_per_m.asDiagonal() *
                        desired_.rotation.transpose();
    const double press = -n.dot(K * (p_d - tool.position));
    const double knn = n.dot(K * n);
    if (press > config_.safety.contact_force_limit_n && knn > 0.0) {
      p_d += ((press - config_.safety.contact_force_limit_n) / knn) * n;
      ++counters_.contact_force_limits;
      contact_force_n_ = config_.safety.contact_force_limit_n;
    } else {
      contact_force_n_ = std::max(0.0, press);
    }
    T_d.translation() = p_d;
    commanded_position_ = p_d;

    law = stiffness_torques(model_, gains, ws_, qd_, T_d, desired_twist_, law_);
    if (law != LawStatus::kOk) {
      fault(FaultCause::kRobotModel);
    } else {
      // v_d is zero unless Σd follows the plan: then the joints' friction on that motion too.
      tau_ = law_.tau_nm +
             joint_friction_torques(model_, ws_, desired_twist_, config_.friction_compensation);
    }
  }

  if (mode_ != Mode::kFault) {
    // Torque magnitude and rate limits, then the NaN guard.
    bool mag = false, rate = false;
    const double dtau = config_.safety.torque_rate_limit_nm_per_s * dt_s_;
    for (Eigen::Index j = 0; j < static_cast<Eigen::Index>(n_); ++j) {
      double t = tau_[j];
      const double lo = tau_prev_[j] - dtau, hi = tau_prev_[j] + dtau;
      if (t < lo || t > hi) {
        t = std::clamp(t, lo, hi);
        rate = true;
      }
      if (std::abs(t) > tau_limit_nm_[j]) {
        t = std::clamp(t, -tau_limit_nm_[j], tau_limit_nm_[j]);
        mag = true;
      }
      tau_[j] = t;
    }
    if (mag) ++counters_.torque_limits;
    if (rate) ++counters_.torque_rate_limits;
    if (!tau_.allFinite()) fault(FaultCause::kNonFiniteOutput);
  }

  if (mode_ == Mode::kFault) {
    if (!joints_.send_damping(config_.safety.fault_damping_nm_s_per_rad).ok())
      ++counters_.bus_send_failures;
    tau_.setZero();
    tau_prev_.setZero();
  } else {
    const bus::SendResult r = joints_.send_torques(std::span<const double>(tau_.data(), n_));
    if (!r.ok()) {
      ++counters_.bus_send_failures;
      if (++bus_fail_streak_ >= config_.safety.bus_send_fault_ticks) fault(FaultCause::kBusSend);
    } else {
      bus_fail_streak_ = 0;
    }
    tau_prev_ = tau_;
  }
  publish(now_ns, wake_latency_ns, rt::monotonic_ns() - t0);
  return mode_;
}

void Controller::publish(std::int64_t now_ns, std::int64_t wake_ns, std::int64_t compute_ns) {
  compute_hist_.record(compute_ns);
  if (wake_ns >= 0) wake_hist_.record(wake_ns);
  mode_atomic_.store(static_cast<std::uint8_t>(mode_), std::memory_order_release);

  Telemetry& t = last_;
  t.now_ns = now_ns;
  t.mode = mode_;
  t.fault = fault_;
  t.blending = blending_;
  t.path_time_s = path_time_s_;
  t.session_id = topo_ != nullptr ? topo_->topology.session_id : 0;
  t.snapshot_sequence = snap_ != nullptr ? snap_->sequence : 0;
  t.snapshot_age_ns = snapshot_age_ns_;
  t.triangle = have_plan_ ? plan_.triangle : geo::kNoTriangle;
  t.canonical = plan_.canonical;
  t.planned_position_m = plan_.desired.position;
  t.desired_position_m = commanded_position_;
  t.desired_velocity_m_s = desired_twist_.head<3>();
  t.desired_quaternion_wxyz = quaternion_wxyz(desired_.rotation);
  t.tool_position_m = ws_.T_base_tool.translation();
  t.tool_quaternion_wxyz = quaternion_wxyz(ws_.T_base_tool.rotation());
  t.normal = plan_.normal;
  t.offset_m = plan_.offset_m;
  t.path_finished = plan_.path_finished;
  t.contact_force_n = contact_force_n_;
  t.joint_count = static_cast<std::uint8_t>(n_);
  for (std::size_t j = 0; j < n_; ++j) {
    t.q_rad[j] = q_[static_cast<Eigen::Index>(j)];
    t.tau_nm[j] = tau_[static_cast<Eigen::Index>(j)];
  }
  t.wake_latency_ns = wake_ns;
  t.compute_ns = compute_ns;
  t.counters = counters_;
  (void)telemetry_->push(t);
}

// ---- non-real-time -------------------------------------------------------------------------

std::string Controller::teach_to_task(const Task& base, Task& out) const {
  const std::size_t n = teach_count_.load(std::memory_order_acquire);
  if (n < 2) return "teach: " + std::to_string(n) + " samples recorded, at least 2 needed";
  std::vector<geo::Vec2> points;
  std::vector<double> times, offsets;
  points.reserve(n);
  times.reserve(n);
  offsets.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const TeachSample& s = (*teach_)[i];
    if (!times.empty() && !(s.t_s > times.back())) continue;
    points.push_back(s.uv_scs);
    times.push_back(s.t_s);
    offsets.push_back(s.offset_m);
  }
  if (points.size() < 2) return "teach: fewer than 2 samples with increasing times";
  out.path = paths::Path{};
  const paths::PathError e = paths::build_timed_polyline(points, times, offsets, out.path);
  if (e != paths::PathError::kOk)
    return "teach: the recording does not make a path: " + std::string(paths::to_string(e));
  out.space = geo::Space::kScs;
  out.offset = paths::OffsetProfile{};
  out.offset.min_m = -1.0;
  out.offset.max_m = 1.0;
  out.group = base.group;
  out.spin_rad = base.spin_rad;
  out.gains = base.gains;
  return {};
}

}  // namespace imp::control
