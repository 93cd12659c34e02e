// One simulated experiment in one process on a virtual clock (DESIGN.md §2 deployment (b) and
// §8): the simulator's world and camera, the full host pipeline on every camera frame, and the
// target's controller tick driving the simulated actuators over a Unix-socket CAN bus — the
// same Controller, JointBus and MIT frames that run on a board.
//
// Clocks. Physics steps at the scenario's rate (1 kHz). A camera frame is processed by the host
// pipeline the moment it is rendered (synchronously, so runs are deterministic); its outputs
// reach the controller `host_latency_s` of simulated time after capture (the modelled
// capture→use latency; the pipeline's real compute time is measured and reported beside it).
// The controller ticks every 1/rate of simulated time, between physics steps.
//
// Evaluation samples are taken at every tick once the controller is TRACKING and has stopped
// blending: the planner's Σd (IMP), the simulated tool (Robot) and, when enabled, the DVP and
// DVPO baselines on the same canonical point, each with the ground truth R(t).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "host/pipeline/pipeline.hpp"
#include "host/pipeline/pipeline_config.hpp"
#include "target/control/controller.hpp"
#include "tools/dryrun/task_spec.hpp"
#include "tools/eval/metrics.hpp"
#include "tools/report/report.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::dryrun {

/// The tracker's accuracy goal on simulated sequences, per frame after the first second: patch
/// RMS against the true sphere at most this over the vertices the tracker saw, and over those it
/// did not [m].
inline constexpr double kPatchVisibleGoalM = 0.5e-3;
inline constexpr double kPatchOccludedGoalM = 1.0e-3;

/// A person guiding the arm in TEACH mode (the demonstration of the paper's Table III): a
/// spring-damper from the person's hand to the tool tip, the hand moving along a path over the
/// object. At `start_s` the controller is asked for TEACH (gravity compensation only, the tool
/// path recorded in the SCS through the inverse map); at start_s + duration_s the hand lets go
/// and the controller is asked to track again.
struct Demonstration {
  double start_s = 3.0;
  double duration_s = 16.0;
  double grab_s = 1.5;  ///< the hand's point blends from the tool onto the path over this time
  double stiffness_n_per_m = 150.0;
  double damping_n_s_per_m = 10.0;
  /// Where the hand pulls the tool, base frame [m], at time t from start_s.
  std::function<Eigen::Vector3d(double)> hand_path;
};

/// What a demonstration recorded.
struct DemonstrationResult {
  std::string error;  ///< empty: `task` holds the recording
  control::Task task;  ///< the recording as an SCS timed polyline (Controller::teach_to_task)
  std::size_t recorded = 0;
  std::size_t dropped = 0;
  double recorded_s = 0.0;  ///< time span of the recording
  /// One sample per recorded point: its (u, v, d) as the canonical point, with the tool's true
  /// pose at that tick as the Robot track. Evaluated like a run, it gives the recording error
  /// (the recorded SCS point mapped back on the true surface against where the tool was).
  std::vector<eval::Sample> recording;
};

struct ExperimentOptions {
  double duration_s = -1.0;       ///< simulated seconds; < 0: the scenario's run.duration_s
  double host_latency_s = 0.040;  ///< modelled capture → snapshot-in-use latency [s]
  bool baselines = true;          ///< also run DVP (robot-free render) and DVPO
  std::string log_dir;            ///< simulator ground-truth log (empty: none)
  /// The host's topologies and snapshots, as `imp host --out` writes them (empty: none).
  std::string snapshot_file;
  /// Non-null: run this demonstration in TEACH mode (the task is followed before and after).
  const Demonstration* demonstration = nullptr;
  /// Called about once per simulated second with (t, duration).
  std::function<void(double, double)> progress;
};

/// Distribution of a measured duration [s].
struct TimingSummary {
  std::size_t count = 0;
  double median_s = 0.0;
  double p99_s = 0.0;
  double max_s = 0.0;
};

struct ExperimentResult {
  std::string scenario_name;
  double simulated_s = 0.0;
  double wall_s = 0.0;
  std::vector<eval::Sample> samples;        ///< evaluated ticks (see the file comment)
  std::vector<report::FrameRecord> frames;  ///< per camera frame: robot occlusion
  std::vector<eval::ForceSample> force;     ///< per tick: commanded offset, true contact force
  double max_contact_force_n = 0.0;
  host::PipelineCounters pipeline;
  control::TickCounters ticks;
  control::ProducerCounters producer;
  std::size_t ticks_by_mode[6] = {};        ///< indexed by control::Mode
  std::size_t baseline_failures = 0;        ///< DVP/DVPO queries without an answer
  TimingSummary pipeline_time;              ///< host pipeline wall time per frame
  TimingSummary segmentation_time, tracking_time;
  TimingSummary tick_compute;               ///< controller tick compute time (wall)
  double mean_visible_fraction = 0.0;       ///< tracker's visible fraction of the patch
  /// The FEM tracker's error on the object's dome (surface vertices above 0.2 R over the
  /// centre), split by whether the vertex had a data term that frame: radial error
  /// |p − c| − R(t) against the true sphere, over every tracked frame. Occluded vertices follow
  /// the elastic forces only (the paper's contribution 3).
  eval::ErrorStats tracking_error_visible_m, tracking_error_occluded_m;
  /// The same on the patch region (vertices within 0.35 rad of the pole: the 3.5 cm patch at
  /// R = 10 cm) per frame: the worst frame's RMS after the first second, visible and occluded.
  double patch_visible_worst_frame_rms_m = 0.0, patch_occluded_worst_frame_rms_m = 0.0;
  std::size_t patch_frames_with_occluded = 0;  ///< frames (after 1 s) with occluded patch vertices
  std::size_t patch_frames_with_visible = 0;   ///< frames (after 1 s) with visible patch vertices
  /// Frames (after 1 s) whose patch RMS exceeds the tracker's accuracy goal: 0.5 mm over the
  /// visible vertices, 1.0 mm over the occluded ones (kPatchVisibleGoalM, kPatchOccludedGoalM).
  std::size_t patch_frames_visible_over = 0, patch_frames_occluded_over = 0;
  /// The DCS's turn about the seed against the SCS (host::dcs_rotation_rad; the simulated object
  /// does not turn, so any is the tracking's and the DEM's): the largest |angle| after 1 s.
  double dcs_rotation_worst_rad = 0.0;
  std::optional<DemonstrationResult> demonstration;  ///< with options.demonstration
};

/// Runs one experiment. @throws std::runtime_error / config::ConfigError on an unusable set-up.
[[nodiscard]] ExperimentResult run_experiment(const sim::Scenario& scenario,
                                              const TaskSpec& task,
                                              const host::PipelineConfig& pipeline,
                                              const control::ControllerConfig& controller,
                                              const ExperimentOptions& options);
/// The same with a controller task built elsewhere (a TEACH recording replayed). Samples are
/// taken only while the path runs (not after a non-looping path's end).
[[nodiscard]] ExperimentResult run_experiment(const sim::Scenario& scenario,
                                              const control::Task& task,
                                              const host::PipelineConfig& pipeline,
                                              const control::ControllerConfig& controller,
                                              const ExperimentOptions& options);

/// The pipeline configuration placed on the scenario's object: mesh pose at the balloon's
/// base centre, hemisphere radius R at t = 0, seed at its pole.
[[nodiscard]] host::PipelineConfig pipeline_for(const sim::Scenario& scenario,
                                                host::PipelineConfig base = {});

/// The column of the paper's Table I that matches a scenario and task, or kNoCondition.
[[nodiscard]] std::size_t paper_condition(const sim::Scenario& scenario, const TaskSpec& task);

}  // namespace imp::dryrun
