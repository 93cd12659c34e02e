// Short evaluation runs of the whole dry-run loop on the virtual clock: the simulated world and
// camera, the full host pipeline, the controller over the CAN frame codec. The bounds are loose
// (a few times what the stage chain achieves) so that a regression in any stage — segmentation,
// tracking, DEM, snapshot, lookup, stiffness law — fails, without flaking on the numbers.
#include "tools/dryrun/experiment.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <string>

#include "tools/dryrun/batch.hpp"
#include "tools/eval/metrics.hpp"
#include "tools/sim/scenario.hpp"

namespace imp::dryrun {
namespace {

const std::string kSource = IMP_TEST_SOURCE_DIR;

struct Fixture {
  sim::Scenario scenario = sim::load_scenario(kSource + "/tools/scenarios/default.toml");
  host::PipelineConfig pipeline =
      host::load_pipeline_config(kSource + "/tools/dryrun/pipeline.toml");
  control::ControllerConfig controller;
};

double cm(double m) { return 100.0 * m; }
double centi_rad(double rad) { return 100.0 * rad; }

// The default scenario (breathing at 0.5 Hz, the arm occluding), the paper's circle in the DCS
// at +3 cm, 6 s, with the DVP/DVPO baselines.
TEST(Experiment, ShortBreathingRunMeetsLooseBoundsInEveryStage) {
  Fixture s;
  ExperimentOptions o;
  o.duration_s = 6.0;
  const ExperimentResult r = run_experiment(s.scenario, TaskSpec{}, s.pipeline, s.controller, o);

  // Every frame went through the pipeline and reached the controller.
  EXPECT_EQ(r.pipeline.frames, 180u);
  EXPECT_EQ(r.pipeline.segmentation_lost, 0u);
  EXPECT_EQ(r.pipeline.tracking_lost, 0u);
  EXPECT_EQ(r.ticks_by_mode[static_cast<int>(control::Mode::kFault)], 0u);
  EXPECT_EQ(r.ticks_by_mode[static_cast<int>(control::Mode::kHold)], 0u);
  EXPECT_GT(r.mean_visible_fraction, 0.2);
  EXPECT_LT(r.mean_visible_fraction, 0.95) << "the arm should occlude part of the patch";
  ASSERT_GT(r.samples.size(), 1000u) << "TRACKING should start within the first second";
  // The tracker on the dome, where it sees the object and where it does not (a run measures
  // 0.4 mm visible, 0.1 mm occluded).
  EXPECT_GT(r.tracking_error_visible_m.count, 1000u);
  EXPECT_GT(r.tracking_error_occluded_m.count, 1000u);
  EXPECT_LT(r.tracking_error_visible_m.rmse, 0.002);
  EXPECT_LT(r.tracking_error_occluded_m.rmse, 0.003);
  // Per frame on the patch region (a run: worst frame 0.6 mm visible, 0.3 mm occluded).
  EXPECT_GT(r.patch_frames_with_occluded, 100u) << "the arm should hide part of the patch";
  EXPECT_LT(r.patch_visible_worst_frame_rms_m, 0.0015);
  EXPECT_LT(r.patch_occluded_worst_frame_rms_m, 0.002);

  const eval::RunMetrics m = eval::evaluate_run(r.samples);
  EXPECT_EQ(m.rejected(), 0u);
  const eval::TrackMetrics& imp = m.track(eval::Track::kImp);
  const eval::TrackMetrics& robot = m.track(eval::Track::kRobot);
  const eval::TrackMetrics& dvpo = m.track(eval::Track::kDvpo);
  ASSERT_FALSE(imp.empty());
  ASSERT_FALSE(robot.empty());
  ASSERT_FALSE(dvpo.empty());
  // Planning (a full run measures r 0.08 cm, θ 0.3, φ 0.7, α 1.4 ×10⁻² rad).
  EXPECT_LT(cm(imp.r_m.rmse), 0.3);
  EXPECT_LT(centi_rad(imp.theta_rad.rmse), 1.5);
  EXPECT_LT(centi_rad(imp.phi_rad.rmse), 2.5);
  EXPECT_LT(centi_rad(imp.angle_rad.rmse), 4.0);
  // Execution by the simulated arm.
  EXPECT_LT(cm(robot.r_m.rmse), 1.0);
  EXPECT_LT(centi_rad(robot.theta_rad.rmse), 3.0);
  EXPECT_LT(centi_rad(robot.phi_rad.rmse), 8.0);
  // The baseline with the robot occluding is clearly worse than the method.
  EXPECT_GT(dvpo.phi_rad.rmse, 3.0 * imp.phi_rad.rmse);
  // Hovering at +3 cm: never in contact.
  EXPECT_EQ(r.max_contact_force_n, 0.0);
}

// A person guides the arm in TEACH mode over the still R = 11 cm balloon; the recording,
// replayed as an SCS task on the still R = 10 cm balloon, is followed.
TEST(Experiment, TeachDemonstrationIsRecordedAndReplayed) {
  Fixture s;
  sim::Scenario demo_scene = s.scenario;
  demo_scene.object.motion = sim::ObjectMotion::kStill;
  demo_scene.object.still_radius_m = 0.11;
  const Eigen::Vector3d centre(s.scenario.object.center_base_m[0],
                               s.scenario.object.center_base_m[1],
                               s.scenario.object.center_base_m[2]);
  Demonstration demo;
  demo.start_s = 2.0;
  demo.duration_s = 4.0;
  const double radius = 0.11, offset = 0.03;
  demo.hand_path = [&](double t) {
    // A quarter of a circle of geodesic radius 2.5 cm about the pole.
    const double psi = 0.5 * std::numbers::pi * t / 4.0, theta = 0.025 / radius;
    const Eigen::Vector3d dir(std::sin(theta) * std::cos(psi), std::sin(theta) * std::sin(psi),
                              std::cos(theta));
    return Eigen::Vector3d(centre + (radius + offset) * dir);
  };
  TaskSpec hold;
  hold.lap_time_s = 600.0;
  ExperimentOptions o;
  o.duration_s = demo.start_s + demo.duration_s + 0.5;
  o.baselines = false;
  o.demonstration = &demo;
  const ExperimentResult r = run_experiment(demo_scene, hold, s.pipeline, s.controller, o);
  ASSERT_TRUE(r.demonstration.has_value());
  const DemonstrationResult& rec = *r.demonstration;
  ASSERT_EQ(rec.error, "");
  EXPECT_GT(r.ticks_by_mode[static_cast<int>(control::Mode::kTeach)], 700u);
  EXPECT_GE(rec.recorded, 190u);  // 4 s at 50 Hz
  EXPECT_EQ(rec.dropped, 0u);
  EXPECT_NEAR(rec.recorded_s, demo.duration_s, 0.1);
  ASSERT_EQ(rec.recording.size(), rec.recorded);
  // The recording mapped back on the true surface is where the tool was.
  const eval::RunMetrics recording = eval::evaluate_run(rec.recording);
  EXPECT_LT(cm(recording.track(eval::Track::kRobot).r_m.rmse), 0.2);
  EXPECT_LT(centi_rad(recording.track(eval::Track::kRobot).theta_rad.rmse), 1.5);
  // The hand moved the tool: the recorded SCS path turns by about a quarter.
  const geo::Vec2 a = rec.recording.front().uv_m, b = rec.recording.back().uv_m;
  const double turned = std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x());
  EXPECT_NEAR(turned, 0.5 * std::numbers::pi, 0.35);

  sim::Scenario replay_scene = demo_scene;
  replay_scene.object.still_radius_m = 0.10;
  ExperimentOptions ro;
  ro.duration_s = 1.5 + rec.recorded_s;
  ro.baselines = false;
  const ExperimentResult replay =
      run_experiment(replay_scene, rec.task, s.pipeline, s.controller, ro);
  ASSERT_GT(replay.samples.size(), 400u);
  const eval::RunMetrics m = eval::evaluate_run(replay.samples);
  EXPECT_EQ(m.rejected(), 0u);
  EXPECT_LT(cm(m.track(eval::Track::kImp).r_m.rmse), 0.3);
  EXPECT_LT(centi_rad(m.track(eval::Track::kImp).theta_rad.rmse), 1.5);
  EXPECT_LT(cm(m.track(eval::Track::kRobot).r_m.rmse), 1.0);
}

// Two runs on two workers, one with a follow-up: every job runs once and results arrive.
TEST(Batch, RunsJobsAndFollowUpsOnWorkers) {
  Fixture s;
  std::atomic<int> done{0};
  std::size_t samples[3] = {};
  auto job = [&](int slot, bool follow) {
    BatchJob j;
    j.label = "job" + std::to_string(slot);
    j.scenario = s.scenario;
    j.task = build_task(TaskSpec{});
    j.seconds = 1.0;
    j.done = [&, slot, follow](ExperimentResult&& r) {
      samples[slot] = r.samples.size();
      ++done;
      std::vector<BatchJob> next;
      if (follow) {
        BatchJob f;
        f.label = "follow-up";
        f.scenario = s.scenario;
        f.task = build_task(TaskSpec{});
        f.seconds = 1.0;
        f.done = [&](ExperimentResult&& rr) {
          samples[2] = rr.samples.size();
          ++done;
          return std::vector<BatchJob>{};
        };
        next.push_back(std::move(f));
      }
      return next;
    };
    return j;
  };
  std::vector<BatchJob> jobs;
  jobs.push_back(job(0, true));
  jobs.push_back(job(1, false));
  BatchOptions o;
  o.workers = 2;
  o.progress = false;
  run_batch(std::move(jobs), s.pipeline, s.controller, o);
  EXPECT_EQ(done.load(), 3);
  // The same scenario, task and length: the same evaluated ticks, whichever thread ran them.
  EXPECT_GT(samples[0], 0u);
  EXPECT_EQ(samples[0], samples[1]);
  EXPECT_EQ(samples[0], samples[2]);
}

TEST(Batch, RethrowsARunsFailure) {
  Fixture s;
  BatchJob j;
  j.label = "bad";
  j.scenario = s.scenario;
  j.scenario.robot.urdf = "/nonexistent/robot.urdf";
  j.task = build_task(TaskSpec{});
  j.seconds = 1.0;
  std::vector<BatchJob> jobs;
  jobs.push_back(std::move(j));
  BatchOptions o;
  o.workers = 2;
  o.progress = false;
  EXPECT_THROW(run_batch(std::move(jobs), s.pipeline, s.controller, o), std::exception);
}

}  // namespace
}  // namespace imp::dryrun
