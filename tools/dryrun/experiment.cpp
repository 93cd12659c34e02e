#include "tools/dryrun/experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>

#include "host/patch/surface_patch.hpp"
#include "host/pipeline/snapshot_file.hpp"
#include "shared/paths/path.hpp"
#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "target/control/loop.hpp"
#include "target/robot/robot_model.hpp"
#include "tools/baselines/direct_visual_planner.hpp"
#include "tools/sim/renderer.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::dryrun {

namespace {

using SteadyClock = std::chrono::steady_clock;

double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

/// The per-frame patch RMS of `frames` after the first second, folded into `result`: the worst
/// frame and the frames beyond the tracker's accuracy goal, visible and occluded.
void summarize_patch_frames(std::span<const report::FrameRecord> frames, ExperimentResult& result) {
  for (const report::FrameRecord& f : frames) {
    if (std::llround(f.t_s * 1e9) < 1'000'000'000) continue;  // t_s came from integer ns
    if (!std::isnan(f.patch_visible_rms_m)) {
      result.patch_visible_worst_frame_rms_m =
          std::max(result.patch_visible_worst_frame_rms_m, f.patch_visible_rms_m);
      ++result.patch_frames_with_visible;
      if (f.patch_visible_rms_m > kPatchVisibleGoalM) ++result.patch_frames_visible_over;
    }
    if (!std::isnan(f.patch_occluded_rms_m)) {
      result.patch_occluded_worst_frame_rms_m =
          std::max(result.patch_occluded_worst_frame_rms_m, f.patch_occluded_rms_m);
      ++result.patch_frames_with_occluded;
      if (f.patch_occluded_rms_m > kPatchOccludedGoalM) ++result.patch_frames_occluded_over;
    }
  }
}

TimingSummary summarize(std::vector<double> v) {
  TimingSummary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median_s = v[v.size() / 2];
  s.p99_s = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  s.max_s = v.back();
  return s;
}

Eigen::Vector3d to_vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

Eigen::Vector3d tool_axis(const std::array<double, 4>& wxyz) {
  const Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  return q.normalized().toRotationMatrix().col(2);
}

/// What the host hands to the target, delayed by the modelled latency.
struct Delivery {
  std::int64_t at_ns = 0;
  std::unique_ptr<geo::PatchTopology> topology;  ///< null: none in this frame
  std::unique_ptr<geo::PatchState> state;        ///< null: no snapshot
  std::int64_t capture_ns = 0;
  std::uint64_t sequence = 0;
  std::uint64_t session = 0;
};

/// The host side of the dry run: the pipeline on every rendered frame, the baselines' clouds
/// and the robot's occlusion of the object.
class HostSide final : public sim::FrameSink {
 public:
  HostSide(const sim::Scenario& scenario, const host::PipelineConfig& config,
           const ExperimentOptions& options, sim::Simulation& simulation)
      : options_(options),
        simulation_(simulation),
        pipeline_(config, [this]() { return simulation_.now_ns(); }),
        robot_free_renderer_(scenario.camera, scenario.object, scenario.scene),
        centre_(scenario.object.center_base_m[0], scenario.object.center_base_m[1],
                scenario.object.center_base_m[2]) {
    if (options.baselines) {
      baseline_front_ = std::make_unique<host::Pipeline>(
          config, [this]() { return simulation_.now_ns(); });
    }
    if (!options.snapshot_file.empty()) {
      snapshot_writer_ = std::make_unique<host::SnapshotFileWriter>(options.snapshot_file);
    }
  }

  /// Flushes the snapshot file, if any; throws naming it when a write failed.
  void close_snapshot_file() {
    if (snapshot_writer_) snapshot_writer_->close();
  }

  void on_frame(const host::RgbdFrame& frame, const sim::FrameGroundTruth& truth) override {
    // The same instant without the robot: the object's unoccluded pixels (occlusion fraction)
    // and the DVP baseline's input.
    sim::SceneState scene;
    simulation_.world().scene_state(scene);
    scene.robot = {};
    robot_free_renderer_.render(scene, frame.sequence, free_frame_, free_truth_);
    report::FrameRecord record;
    record.t_s = 1e-9 * static_cast<double>(frame.capture_time_ns);
    record.occlusion_fraction =
        free_truth_.object_pixels == 0
            ? 0.0
            : 1.0 - static_cast<double>(truth.object_pixels) /
                        static_cast<double>(free_truth_.object_pixels);
    record.occlusion_fraction = std::clamp(record.occlusion_fraction, 0.0, 1.0);

    // The tool's position as the target reports it (its forward kinematics, ControllerStatus
    // in the split), for the point cloud's clearance around the tool.
    const host::RgbdFrame* input = &frame;
    if (tool_position_m && pipeline_.config().point_cloud.tool_clearance_m > 0.0) {
      tool_frame_ = frame;
      tool_frame_.tool_position_m = tool_position_m;
      input = &tool_frame_;
    }
    const auto t0 = SteadyClock::now();
    pipeline_.front(*input, front_);
    const host::PipelineOutput& out = pipeline_.back(front_);
    pipeline_s.push_back(seconds_since(t0));
    segmentation_s.push_back(out.times.segmentation_s);
    tracking_s.push_back(out.times.tracking_s);
    if (out.state != nullptr) {
      visible_sum += out.quality.visible_fraction;
      ++visible_count;
    }
    if (out.tracked != nullptr && out.tracked->positions_m.size() == out.tracked->visible.size()) {
      double patch_sq[2] = {0.0, 0.0};  // [occluded, visible]
      std::size_t patch_n[2] = {0, 0};
      for (std::size_t v = 0; v < out.tracked->positions_m.size(); ++v) {
        const Eigen::Vector3d d = out.tracked->positions_m[v] - centre_;
        if (d.z() < 0.2 * truth.radius_m) continue;  // the base and the rim
        const double e = d.norm() - truth.radius_m;
        const int seen = out.tracked->visible[v] ? 1 : 0;
        (seen ? dome_visible : dome_occluded).add(e);
        if (d.z() >= std::cos(kPatchPolarRad) * d.norm()) {
          patch_sq[seen] += e * e;
          ++patch_n[seen];
        }
      }
      double rms[2];
      for (int seen = 0; seen < 2; ++seen)
        rms[seen] = patch_n[seen] == 0
                        ? std::numeric_limits<double>::quiet_NaN()
                        : std::sqrt(patch_sq[seen] / static_cast<double>(patch_n[seen]));
      record.patch_occluded_rms_m = rms[0];
      record.patch_visible_rms_m = rms[1];
    }
    frames.push_back(record);
    if (out.topology != nullptr) {
      session_topology_ = std::make_unique<geo::PatchTopology>(*out.topology);
    }
    if (out.state != nullptr && session_topology_ != nullptr &&
        frame.capture_time_ns >= 1'000'000'000) {
      const double turn = std::abs(host::dcs_rotation_rad(*session_topology_, *out.state));
      dcs_rotation_worst = std::max(dcs_rotation_worst, turn);
    }
    if (options_.baselines) {
      if (front_.ok) dvpo_cloud = front_.cloud;
      baseline_front_->front(free_frame_, free_front_);
      if (free_front_.ok) dvp_cloud = free_front_.cloud;
    }

    if (snapshot_writer_) {
      if (out.topology != nullptr) snapshot_writer_->write_topology(*out.topology);
      if (out.snapshot != nullptr) snapshot_writer_->write_snapshot(*out.snapshot);
    }
    if (out.topology == nullptr && out.state == nullptr) return;
    Delivery d;
    d.at_ns = frame.capture_time_ns +
              static_cast<std::int64_t>(std::llround(options_.host_latency_s * 1e9));
    d.capture_ns = out.capture_time_ns;
    d.sequence = out.frame_sequence;
    d.session = pipeline_.session_id();
    if (out.topology != nullptr) {
      d.topology = std::make_unique<geo::PatchTopology>(*out.topology);
      if (scs_radius_m < 0.0) scs_radius_m = truth.radius_m;
    }
    if (out.state != nullptr) {
      d.state = std::make_unique<geo::PatchState>(*out.state);
      d.sequence = out.snapshot != nullptr ? out.snapshot->header.sequence : d.sequence;
    }
    pending.push_back(std::move(d));
  }

  [[nodiscard]] const host::PipelineCounters& counters() const { return pipeline_.counters(); }

  std::deque<Delivery> pending;
  /// The controller's latest measured tool position (its telemetry; the split's ControllerStatus).
  std::optional<Eigen::Vector3d> tool_position_m;
  std::vector<report::FrameRecord> frames;
  std::vector<double> pipeline_s, segmentation_s, tracking_s;
  host::PointCloud dvp_cloud, dvpo_cloud;
  double visible_sum = 0.0;
  std::size_t visible_count = 0;
  double scs_radius_m = -1.0;  ///< true R when the SCS was made (the first topology's frame)
  eval::StatsAccumulator dome_visible, dome_occluded;  ///< tracker radial errors [m]
  double dcs_rotation_worst = 0.0;  ///< largest |DCS turn against the SCS| after 1 s [rad]
  static constexpr double kPatchPolarRad = 0.35;

 private:
  const ExperimentOptions& options_;
  sim::Simulation& simulation_;
  host::Pipeline pipeline_;
  std::unique_ptr<host::Pipeline> baseline_front_;
  std::unique_ptr<host::SnapshotFileWriter> snapshot_writer_;
  sim::Renderer robot_free_renderer_;
  host::RgbdFrame free_frame_;
  host::RgbdFrame tool_frame_;  ///< the camera frame with the tool position attached
  sim::FrameGroundTruth free_truth_;
  host::FrontResult front_, free_front_;
  Eigen::Vector3d centre_;
  std::unique_ptr<geo::PatchTopology> session_topology_;  ///< the current session's, for its SCS
};

/// Uniform inflation: a material point keeps its direction from the centre, so the SCS point
/// (u, v), made when the radius was `scs_radius_m`, is at this direction at radius `radius_m`.
Eigen::Vector3d material_point(const Eigen::Vector3d& centre, double radius_m, double scs_radius_m,
                               const geo::Vec2& uv) {
  const double theta = uv.norm() / scs_radius_m;
  const double phi = std::atan2(uv.y(), uv.x());
  const Eigen::Vector3d dir(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            std::cos(theta));
  return centre + radius_m * dir;
}

/// The person of a Demonstration: pulls the tool tip with a spring-damper towards the hand's
/// point, which starts where the tool is and blends onto the hand path over grab_s.
class Hand {
 public:
  explicit Hand(const Demonstration* demo) : demo_(demo) {}

  /// Before each physics step: the hand's force, and the TEACH/track requests at the ends.
  void before_step(sim::World& world, control::Controller& controller) {
    if (demo_ == nullptr) return;
    const double t = world.now_s() - demo_->start_s;
    if (t < 0.0 || released_) return;
    if (!grabbed_) {
      controller.request_mode(control::ModeRequest::kTeach);
      grab_from_ = world.tool_pose().translation();
      grabbed_ = true;
    }
    if (t >= demo_->duration_s) {
      world.set_tool_external_force(Eigen::Vector3d::Zero());
      controller.request_mode(control::ModeRequest::kTrack);
      released_ = true;
      return;
    }
    const Eigen::Vector3d on_path = demo_->hand_path(t);
    const double w = demo_->grab_s > 0.0 ? std::clamp(t / demo_->grab_s, 0.0, 1.0) : 1.0;
    const double blend = w * w * (3.0 - 2.0 * w);  // smoothstep: no jerk when grabbing
    const Eigen::Vector3d hand = grab_from_ + blend * (on_path - grab_from_);
    const Eigen::Vector3d force = demo_->stiffness_n_per_m * (hand - world.tool_pose().translation()) -
                                  demo_->damping_n_s_per_m * world.tool_velocity();
    world.set_tool_external_force(force);
  }

  DemonstrationResult result(const control::Controller& controller, const control::Task& base,
                             const Eigen::Vector3d& centre, double scs_radius_m,
                             const sim::World& world) const {
    DemonstrationResult r;
    const control::TickCounters& c = controller.counters();
    r.recorded = c.teach_samples;
    r.dropped = c.teach_dropped;
    if (controller.mode() == control::Mode::kTeach) {
      r.error = "the run ended while still in TEACH";
      return r;
    }
    r.error = controller.teach_to_task(base, r.task);
    const std::span<const control::TeachSample> rec = controller.teach_samples();
    if (!rec.empty()) r.recorded_s = rec.back().t_s;
    if (scs_radius_m <= 0.0) return r;
    for (const control::TeachSample& ts : rec) {
      const auto it = std::lower_bound(
          tool_path.begin(), tool_path.end(), ts.at_ns,
          [](const ToolAt& a, std::int64_t t) { return a.t_ns < t; });
      if (it == tool_path.end() || it->t_ns != ts.at_ns) continue;
      eval::Sample s;
      s.t_s = 1e-9 * static_cast<double>(ts.at_ns);
      s.radius_m = world.object_radius_m(s.t_s);
      s.centre_m = centre;
      s.uv_m = ts.uv_scs;
      s.space = eval::Space::kScs;
      s.offset_m = ts.offset_m;
      s.material_point_m = material_point(centre, s.radius_m, scs_radius_m, ts.uv_scs);
      s.poses[static_cast<std::size_t>(eval::Track::kRobot)] =
          eval::ToolPose{it->pose.translation(), it->pose.rotation().col(2)};
      r.recording.push_back(std::move(s));
    }
    return r;
  }

  struct ToolAt {
    std::int64_t t_ns;
    Eigen::Isometry3d pose;
  };
  std::vector<ToolAt> tool_path;  ///< the tool's true pose at every TEACH tick

 private:
  const Demonstration* demo_;
  bool grabbed_ = false;
  bool released_ = false;
  Eigen::Vector3d grab_from_ = Eigen::Vector3d::Zero();
};

}  // namespace

host::PipelineConfig pipeline_for(const sim::Scenario& scenario, host::PipelineConfig base) {
  const auto& c = scenario.object.center_base_m;
  const double r0 = scenario.object.motion == sim::ObjectMotion::kStill
                        ? scenario.object.still_radius_m
                        : scenario.object.r_min_m +
                              (scenario.object.r_max_m - scenario.object.r_min_m) *
                                  (1.0 - std::cos(scenario.object.phase_rad)) / 2.0;
  if (base.object.file.empty()) base.object.radius_m = r0;
  base.object.position_m = c;
  base.patch.seed_point_m = {c[0], c[1], c[2] + r0};
  return base;
}

std::size_t paper_condition(const sim::Scenario& scenario, const TaskSpec& task) {
  if (task.space != geo::Space::kDcs || std::abs(task.offset_m - 0.03) > 1e-9 ||
      task.ramp_rate_m_per_s != 0.0 || task.kind == PathKind::kSpiral) {
    return report::kNoCondition;
  }
  const auto kind = task.kind == PathKind::kCircle ? eval::paper::PathKind::kCircle
                                                    : eval::paper::PathKind::kCombined;
  for (std::size_t i = 0; i < eval::paper::kTable1Conditions; ++i) {
    const auto& col = eval::paper::kTable1Columns[i];
    if (col.path != kind) continue;
    if (scenario.object.motion == sim::ObjectMotion::kStill) {
      if (col.still_radius_m > 0 && std::abs(col.still_radius_m - scenario.object.still_radius_m) < 1e-6) return i;
    } else if (col.frequency_hz > 0 &&
               std::abs(col.frequency_hz - scenario.object.frequency_hz) < 1e-9) {
      return i;
    }
  }
  return report::kNoCondition;
}

ExperimentResult run_experiment(const sim::Scenario& scenario, const TaskSpec& task_spec,
                                const host::PipelineConfig& pipeline_config,
                                const control::ControllerConfig& controller_config,
                                const ExperimentOptions& options) {
  return run_experiment(scenario, build_task(task_spec), pipeline_config, controller_config,
                        options);
}

ExperimentResult run_experiment(const sim::Scenario& scenario, const control::Task& task,
                                const host::PipelineConfig& pipeline_config,
                                const control::ControllerConfig& controller_config,
                                const ExperimentOptions& options) {
  const auto wall0 = SteadyClock::now();
  ExperimentResult result;
  result.scenario_name = scenario.name;
  const double duration_s = options.duration_s >= 0.0 ? options.duration_s : scenario.run.duration_s;

  // The target: robot model, CAN bus to the simulated actuators, controller.
  robot::ParseResult parsed = robot::parse_urdf_file(sim::resolved_urdf_path(scenario.robot));
  if (!parsed.model) throw std::runtime_error("robot model: " + parsed.error);
  const robot::RobotModel& model = *parsed.model;
  bus::UnixCanBus::Pair wires = bus::UnixCanBus::make_socket_pair();
  if (!wires.ok()) throw std::runtime_error("CAN socket pair: " + wires.error);
  bus::JointBus joints(*wires.a, scenario.actuators.joint_bus_config());
  control::Controller controller(controller_config, model, joints);
  control::SteppedLoop loop(controller);
  if (std::string why; controller.set_task(task, &why) != control::OfferStatus::kOk) {
    throw std::runtime_error("task rejected by the controller: " + why);
  }

  // The world and the host.
  sim::SimulationOptions sim_options;
  sim_options.log_dir = options.log_dir;
  sim::Simulation simulation(scenario, sim_options);
  simulation.attach_actuator_bus(*wires.b);
  const host::PipelineConfig placed = pipeline_for(scenario, pipeline_config);
  HostSide host(scenario, placed, options, simulation);
  simulation.add_frame_sink(host);

  std::optional<baselines::DirectVisualPlanner> dvp, dvpo;
  const Eigen::Vector3d centre = to_vec(scenario.object.center_base_m);
  if (options.baselines) {
    const Eigen::Vector3d seed_m = to_vec(placed.patch.seed_point_m);
    dvp.emplace(seed_m, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
    dvpo.emplace(seed_m, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  }

  const auto tick_ns = static_cast<std::int64_t>(std::llround(1e9 / controller_config.rate_hz));
  const auto end_ns = static_cast<std::int64_t>(std::llround(duration_s * 1e9));
  std::int64_t next_tick_ns = 0;
  std::int64_t next_progress_ns = 1'000'000'000;
  std::vector<double> tick_compute_s;
  control::Telemetry tm;
  Hand hand(options.demonstration);
  while (simulation.now_ns() < end_ns) {
    hand.before_step(simulation.world(), controller);
    if (!simulation.step()) throw std::runtime_error("the CAN bus to the actuators closed");
    const std::int64_t now = simulation.now_ns();
    if (now < next_tick_ns) continue;
    next_tick_ns += tick_ns;

    while (!host.pending.empty() && host.pending.front().at_ns <= now) {
      Delivery& d = host.pending.front();
      if (d.topology) {
        std::string why;
        if (controller.offer_topology(*d.topology, &why) != control::OfferStatus::kOk) {
          throw std::runtime_error("the controller refused the pipeline's topology: " + why);
        }
      }
      if (d.state) (void)controller.offer_snapshot(*d.state, d.capture_ns, d.sequence, d.session);
      host.pending.pop_front();
    }

    const control::Mode mode = loop.step(now);
    ++result.ticks_by_mode[static_cast<std::size_t>(mode)];
    while (controller.pop_telemetry(tm)) {
      tick_compute_s.push_back(1e-9 * static_cast<double>(tm.compute_ns));
      host.tool_position_m = tm.tool_position_m;
      const double t_s = 1e-9 * static_cast<double>(tm.now_ns);
      const Eigen::Isometry3d tool = simulation.world().tool_pose();
      const sim::ContactState& contact = simulation.world().contact();
      const double offset = tm.offset_m;
      result.max_contact_force_n = std::max(result.max_contact_force_n, contact.force_n);
      if (tm.mode == control::Mode::kTeach) hand.tool_path.push_back({tm.now_ns, tool});
      if (tm.mode != control::Mode::kTracking || tm.blending || tm.path_finished) continue;
      result.force.push_back({t_s, offset, contact.force_n, contact.in_contact});

      eval::Sample s;
      s.t_s = t_s;
      s.radius_m = simulation.world().object_radius_m(t_s);
      s.centre_m = centre;
      s.uv_m = tm.canonical;
      s.space = task.space == geo::Space::kDcs ? eval::Space::kDcs : eval::Space::kScs;
      s.offset_m = offset;
      if (task.space == geo::Space::kScs && host.scs_radius_m > 0.0) {
        s.material_point_m = material_point(centre, s.radius_m, host.scs_radius_m, tm.canonical);
      }
      s.poses[static_cast<std::size_t>(eval::Track::kImp)] =
          eval::ToolPose{tm.planned_position_m, tool_axis(tm.desired_quaternion_wxyz)};
      s.poses[static_cast<std::size_t>(eval::Track::kRobot)] =
          eval::ToolPose{tool.translation(), tool.rotation().col(2)};
      if (options.baselines) {
        baselines::DvpPose p;
        if (!host.dvp_cloud.points.empty() &&
            dvp->plan(host.dvp_cloud, tm.canonical, offset, p) == baselines::DvpStatus::kOk) {
          s.poses[static_cast<std::size_t>(eval::Track::kDvp)] = eval::ToolPose{p.tip_m, p.axis};
        } else {
          ++result.baseline_failures;
        }
        if (!host.dvpo_cloud.points.empty() &&
            dvpo->plan(host.dvpo_cloud, tm.canonical, offset, p) == baselines::DvpStatus::kOk) {
          s.poses[static_cast<std::size_t>(eval::Track::kDvpo)] = eval::ToolPose{p.tip_m, p.axis};
        } else {
          ++result.baseline_failures;
        }
      }
      result.samples.push_back(std::move(s));
    }
    if (options.progress && now >= next_progress_ns) {
      options.progress(1e-9 * static_cast<double>(now), duration_s);
      next_progress_ns += 1'000'000'000;
    }
  }
  loop.stop(simulation.now_ns());
  simulation.flush();
  host.close_snapshot_file();

  result.simulated_s = 1e-9 * static_cast<double>(simulation.now_ns());
  result.frames = std::move(host.frames);
  result.pipeline = host.counters();
  result.ticks = controller.counters();
  result.producer = controller.producer_counters();
  result.pipeline_time = summarize(host.pipeline_s);
  result.segmentation_time = summarize(host.segmentation_s);
  result.tracking_time = summarize(host.tracking_s);
  result.tick_compute = summarize(tick_compute_s);
  result.mean_visible_fraction =
      host.visible_count == 0 ? 0.0 : host.visible_sum / static_cast<double>(host.visible_count);
  result.tracking_error_visible_m = host.dome_visible.stats();
  result.tracking_error_occluded_m = host.dome_occluded.stats();
  result.dcs_rotation_worst_rad = host.dcs_rotation_worst;
  summarize_patch_frames(result.frames, result);
  if (options.demonstration != nullptr) {
    result.demonstration = hand.result(controller, task, centre, host.scs_radius_m,
                                       simulation.world());
  }
  result.wall_s = seconds_since(wall0);
  return result;
}

}  // namespace imp::dryrun
