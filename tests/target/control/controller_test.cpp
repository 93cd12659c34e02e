// The controller on a fake bus: modes and their transitions, the outage script of issue 3, every
// safety limit, rejected inputs, the CAN timeout, topology swaps and TEACH.
#include "target/control/controller.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <thread>
#include <vector>

#include "shared/config/config.hpp"
#include "shared/paths/path_builders.hpp"
#include "tests/support/concurrency_probe.hpp"
#include "tests/target/control/controller_harness.hpp"

namespace imp::control {
namespace {

using test::ControllerHarness;
constexpr std::int64_t kSnapshotPeriodNs = 33'333'333;  // 30 Hz

Task circle_task(double offset_m = 0.03) {
  Task t;
  EXPECT_EQ(paths::build_circle({0, 0}, 0.025, 0.02, 0.0, false, offset_m, t.path),
            paths::PathError::kOk);
  t.space = geo::Space::kDcs;
  return t;
}

ControllerConfig quiet_config() {
  ControllerConfig c;
  c.safety.contact_force_limit_n = 500.0;  // so that the commanded Σd is the step-limited Σd
  return c;
}

/// Ticks with snapshots, then settles the blend so that the controller is in steady tracking.
void start_tracking(ControllerHarness& h, double seconds = 2.0) {
  ASSERT_EQ(h.controller->set_task(circle_task()), OfferStatus::kOk);
  h.offer_topology();
  h.run(seconds, kSnapshotPeriodNs);
  ASSERT_EQ(h.controller->mode(), Mode::kTracking);
  ASSERT_FALSE(h.last().blending);
}

TEST(Controller, WaitsForTopologyAndSnapshotThenTracks) {
  ControllerHarness h(quiet_config());
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(h.tick(), Mode::kWaitTopology);
  EXPECT_EQ(h.actuators->motor(0).enter_motor_mode, 1u);
  h.offer_topology();
  EXPECT_EQ(h.tick(), Mode::kWaitTopology);  // a topology alone is not enough
  EXPECT_EQ(h.controller->counters().topology_swaps, 1u);
  ASSERT_EQ(h.offer_snapshot(), OfferStatus::kOk);
  EXPECT_EQ(h.tick(), Mode::kTracking);
  EXPECT_TRUE(h.last().blending);
  EXPECT_GE(h.last().triangle, 0);
  // Without a task the tool hovers over the seed at the hold offset (5 cm above the pole).
  h.run(2.0, kSnapshotPeriodNs);
  EXPECT_FALSE(h.last().blending);
  EXPECT_NEAR((h.last().desired_position_m - test::kBalloonCenter).z(), 0.10 + 0.05, 1e-4);
}

struct OutageRecord {
  std::vector<Mode> transitions;
  double max_blend_step_m = 0.0;
  double max_blend_step_rad = 0.0;
  int blend_ticks = 0;
  bool path_paused_ok = true;
  bool modes_follow_age = true;
  std::uint64_t commands_missing = 0;
  geo::Vec3 hold_position = geo::Vec3::Zero();
};

OutageRecord run_outage(double outage_s) {
  const ControllerConfig config = quiet_config();
  ControllerHarness h(config);
  start_tracking(h);
  OutageRecord rec;
  rec.transitions.push_back(h.controller->mode());
  const std::int64_t outage_end = h.now_ns + rt::s_to_ns(outage_s);
  const std::int64_t end = outage_end + 3 * rt::kNsPerSecond;
  std::int64_t next_snapshot = outage_end;
  geo::Vec3 prev_p = h.last().desired_position_m;
  Eigen::Quaterniond prev_q(
      h.last().desired_quaternion_wxyz[0], h.last().desired_quaternion_wxyz[1],
      h.last().desired_quaternion_wxyz[2], h.last().desired_quaternion_wxyz[3]);
  double prev_path_t = h.last().path_time_s;
  bool resumed = false;
  while (h.now_ns < end) {
    if (h.now_ns >= next_snapshot) {
      (void)h.offer_snapshot();
      next_snapshot += kSnapshotPeriodNs;
    }
    const std::uint64_t before = h.actuators->motor(0).commands;
    const Mode m = h.tick();
    if (h.actuators->motor(0).commands != before + 1) ++rec.commands_missing;
    const Telemetry& t = h.last();
    if (m != rec.transitions.back()) rec.transitions.push_back(m);
    const std::int64_t age = t.snapshot_age_ns;
    const Mode expected = age > rt::s_to_ns(config.modes.hold_after_s)    ? Mode::kHold
                          : age > rt::s_to_ns(config.modes.stale_after_s) ? Mode::kStale
                                                                          : Mode::kTracking;
    if (m != expected) {
      if (rec.modes_follow_age)
        ADD_FAILURE() << "age " << age << " ns: mode " << to_string(m) << ", expected "
                      << to_string(expected);
      rec.modes_follow_age = false;
    }
    if ((m == Mode::kStale || m == Mode::kHold) && t.path_time_s != prev_path_t)
      rec.path_paused_ok = false;
    if (m == Mode::kHold) rec.hold_position = t.desired_position_m;
    if (m == Mode::kTracking && rec.transitions.size() > 1) resumed = true;
    const Eigen::Quaterniond q(t.desired_quaternion_wxyz[0], t.desired_quaternion_wxyz[1],
                               t.desired_quaternion_wxyz[2], t.desired_quaternion_wxyz[3]);
    if (resumed && t.blending) {
      ++rec.blend_ticks;
      rec.max_blend_step_m = std::max(rec.max_blend_step_m, (t.desired_position_m - prev_p).norm());
      rec.max_blend_step_rad = std::max(rec.max_blend_step_rad, q.angularDistance(prev_q));
    }
    prev_p = t.desired_position_m;
    prev_q = q;
    prev_path_t = t.path_time_s;
  }
  return rec;
}

TEST(ControllerOutage, ATenthOfASecondStaysTracking) {
  const OutageRecord r = run_outage(0.1);
  EXPECT_EQ(r.transitions, std::vector<Mode>{Mode::kTracking});
  EXPECT_TRUE(r.modes_follow_age);
  EXPECT_EQ(r.commands_missing, 0u);
}

TEST(ControllerOutage, TwoSecondsGoStaleThenHoldThenBlendBack) {
  const OutageRecord r = run_outage(2.0);
  EXPECT_EQ(r.transitions,
            (std::vector<Mode>{Mode::kTracking, Mode::kStale, Mode::kHold, Mode::kTracking}));
  EXPECT_TRUE(r.modes_follow_age);
  EXPECT_TRUE(r.path_paused_ok);
  EXPECT_EQ(r.commands_missing, 0u);
  const ModeConfig m;
  EXPECT_GT(r.blend_ticks, 5);  // it did blend (hold pose 2 cm above the track)
  EXPECT_LE(r.max_blend_step_m, m.blend_step_m + 1e-12);
  EXPECT_LE(r.max_blend_step_rad, m.blend_step_rad + 1e-9);
}

TEST(ControllerOutage, ThirtySecondsHoldAtTheSafeOffset) {
  const OutageRecord r = run_outage(30.0);
  EXPECT_EQ(r.transitions,
            (std::vector<Mode>{Mode::kTracking, Mode::kStale, Mode::kHold, Mode::kTracking}));
  EXPECT_TRUE(r.modes_follow_age);
  EXPECT_TRUE(r.path_paused_ok);
  EXPECT_EQ(r.commands_missing, 0u);
  // HOLD: 5 cm above the sphere (R = 10 cm), along the normal of the last path point.
  EXPECT_NEAR((r.hold_position - test::kBalloonCenter).norm(), 0.10 + 0.05, 2e-4);
  const ModeConfig m;
  EXPECT_LE(r.max_blend_step_m, m.blend_step_m + 1e-12);
}

// The damping is taken relative to Σd's velocity along the path (damp_relative_to_path): that
// velocity is the rate of the planned pose while tracking, and zero whenever the path pauses.
TEST(ControllerDamping, RelativeToThePathWhileTrackingAtRestOtherwise) {
  ControllerHarness h(quiet_config());
  start_tracking(h);
  const Telemetry* t = &h.last();
  geo::Vec3 prev_p = t->planned_position_m, prev_v = t->desired_velocity_m_s;
  double worst = 0.0, slowest = 1.0, fastest = 0.0;
  for (int i = 0; i < 400; ++i) {
    if (i % 7 == 0) {
      ASSERT_EQ(h.offer_snapshot(), OfferStatus::kOk);
    }
    ASSERT_EQ(h.tick(), Mode::kTracking);
    t = &h.last();
    const geo::Vec3 rate = (t->planned_position_m - prev_p) / 0.005;
    const geo::Vec3 mid = 0.5 * (prev_v + t->desired_velocity_m_s);
    worst = std::max(worst, (mid - rate).norm() / rate.norm());
    slowest = std::min(slowest, t->desired_velocity_m_s.norm());
    fastest = std::max(fastest, t->desired_velocity_m_s.norm());
    prev_p = t->planned_position_m;
    prev_v = t->desired_velocity_m_s;
  }
  EXPECT_LT(worst, 0.02) << "v_d against the difference quotient of the planned Σd";
  // 2 cm/s on the canonical circle of 2.5 cm is (R + d) sin(s/R) / s · 2 cm/s at the tool.
  const double tool_speed = 0.13 * std::sin(0.25) / 0.025 * 0.02;
  EXPECT_NEAR(slowest, tool_speed, 0.03 * tool_speed);
  EXPECT_NEAR(fastest, tool_speed, 0.03 * tool_speed);

  // No snapshots: STALE pauses the path, and Σd rests.
  h.run(0.5);
  ASSERT_EQ(h.controller->mode(), Mode::kStale);
  EXPECT_EQ(h.last().desired_velocity_m_s, geo::Vec3::Zero());

  // Switched off, the damping acts on the tool's absolute velocity again.
  ControllerConfig absolute = quiet_config();
  absolute.damp_relative_to_path = false;
  ControllerHarness a(absolute);
  start_tracking(a);
  EXPECT_EQ(a.last().desired_velocity_m_s, geo::Vec3::Zero());
}

// Latency compensation: snapshots of a surface rising steadily, each captured 40 ms before it is
// offered. With the prediction the planned point is where the surface is at the tick; without it,
// where it was at the capture.
struct RisingRun {
  std::vector<geo::Vec3> planned;
  std::vector<std::int64_t> tick_ns;
  std::vector<std::int64_t> age_ns;
};

/// `growth_m_per_s2`: the sphere's radius also grows as ½·a·t² (every vertex moving along its
/// radius, the breathing object's motion).
RisingRun run_rising(const ControllerConfig& config, const geo::Vec3& velocity,
                     double growth_m_per_s2 = 0.0) {
  ControllerHarness h(config);
  start_tracking(h);
  const std::int64_t t0 = h.now_ns, age = 40 * rt::kNsPerMs;
  const auto base = h.patch->state.position;
  RisingRun run;
  std::int64_t next_snapshot = t0;
  while (h.now_ns < t0 + 2 * rt::kNsPerSecond) {
    if (h.now_ns >= next_snapshot) {
      const double captured_s = 1e-9 * static_cast<double>(h.now_ns - age - t0);
      for (std::uint32_t v = 0; v < h.patch->state.vertex_count; ++v)
        h.patch->state.position[v] =
            base[v] + captured_s * velocity +
            0.5 * growth_m_per_s2 * captured_s * captured_s * (base[v] - test::kBalloonCenter).normalized();
      EXPECT_EQ(h.offer_snapshot(age), OfferStatus::kOk);
      next_snapshot += kSnapshotPeriodNs;
    }
    run.tick_ns.push_back(h.now_ns - t0);
    EXPECT_EQ(h.tick(), Mode::kTracking);
    run.planned.push_back(h.last().planned_position_m);
    run.age_ns.push_back(h.last().snapshot_age_ns);
  }
  return run;
}

TEST(ControllerPrediction, ASteadilyMovingSurfaceIsPlannedWhereItIsAtTheTick) {
  const geo::Vec3 v(0.0, 0.004, 0.01);  // m/s
  const RisingRun still = run_rising(quiet_config(), geo::Vec3::Zero());
  const RisingRun predicted = run_rising(quiet_config(), v);
  ControllerConfig off = quiet_config();
  off.extrapolate_max_s = 0.0;
  const RisingRun as_captured = run_rising(off, v);
  ASSERT_EQ(still.planned.size(), predicted.planned.size());
  ASSERT_EQ(still.planned.size(), as_captured.planned.size());
  double worst_predicted = 0.0, worst_captured = 0.0, mean_lag = 0.0;
  int n = 0;
  for (std::size_t k = 20; k < still.planned.size(); ++k, ++n) {  // after two snapshots
    const double t = 1e-9 * static_cast<double>(still.tick_ns[k]);
    const double capture = t - 1e-9 * static_cast<double>(as_captured.age_ns[k]);
    worst_predicted = std::max(
        worst_predicted, (predicted.planned[k] - still.planned[k] - t * v).norm());
    worst_captured = std::max(
        worst_captured, (as_captured.planned[k] - still.planned[k] - capture * v).norm());
    mean_lag += (t * v - (as_captured.planned[k] - still.planned[k])).norm();
  }
  mean_lag /= n;
  EXPECT_LT(worst_predicted, 1e-9);
  EXPECT_LT(worst_captured, 1e-9);
  // What the prediction removes: 40 ms plus on average ~15 ms of snapshot age at 10.8 mm/s.
  EXPECT_GT(mean_lag, 0.5e-3);
}

TEST(ControllerPrediction, TheFitFollowsAnAcceleratingSurfaceWhereTheAverageLags) {
  // The sphere grows ever faster, at a constant 0.05 m/s² (about the breathing balloon's peak
  // radial acceleration at 0.5 Hz). The quadratic fit's slope at the newest snapshot is exact,
  // so the planned point misses only the prediction's own linearity, a·age²/2; the exponential
  // average (velocity_window = 0) lags the speed by about a·dt·(1 − w)/w.
  // (No spatial passes: averaging the radial vectors of a curved patch would shorten them.)
  const double a = 0.05;
  ControllerConfig fit_config = quiet_config();
  fit_config.velocity_spatial_passes = 0;
  const RisingRun still = run_rising(fit_config, geo::Vec3::Zero());
  const RisingRun fit = run_rising(fit_config, geo::Vec3::Zero(), a);
  ControllerConfig average_config = fit_config;
  average_config.velocity_window = 0;
  const RisingRun average = run_rising(average_config, geo::Vec3::Zero(), a);
  ASSERT_EQ(still.planned.size(), fit.planned.size());
  double fit_excess = 0.0, fit_mean = 0.0, average_mean = 0.0;
  int n = 0;
  const int from = static_cast<int>(fit.planned.size()) / 2;  // the fit's window and the average's
  for (std::size_t k = static_cast<std::size_t>(from); k < still.planned.size(); ++k, ++n) {
    const double t = 1e-9 * static_cast<double>(still.tick_ns[k]);
    const double age = 1e-9 * static_cast<double>(fit.age_ns[k]);
    const geo::Vec3 truth =
        0.5 * a * t * t * (still.planned[k] - test::kBalloonCenter).normalized();
    const double e_fit = (fit.planned[k] - still.planned[k] - truth).norm();
    fit_excess = std::max(fit_excess, e_fit - 0.5 * a * age * age);
    fit_mean += e_fit;
    average_mean += (average.planned[k] - still.planned[k] - truth).norm();
  }
  fit_mean /= n;
  average_mean /= n;
  std::printf("accelerating surface: mean planning error %.1f um with the fit, %.1f um with the "
              "average\n", 1e6 * fit_mean, 1e6 * average_mean);
  EXPECT_LT(fit_excess, 5e-6);  // µm: the grown cap keeps its DCS and normals
  EXPECT_GT(average_mean, 4.0 * fit_mean);
}

// One vertex's jitter in one snapshot is spread over its neighbours before it becomes a velocity:
// the hover point over that vertex is predicted much less far than from the raw difference.
double lone_jitter_shift(std::int64_t passes, double extrapolate_max_s) {
  ControllerConfig c = quiet_config();
  c.velocity_spatial_passes = passes;
  c.extrapolate_max_s = extrapolate_max_s;
  c.velocity_window = 0;  // the average, whose response to one difference is its weight
  ControllerHarness h(c);
  h.offer_topology();
  h.run(1.0, kSnapshotPeriodNs);  // hover over the seed vertex on a still surface
  const std::uint32_t seed = h.patch->topology.seed_vertex;
  h.patch->state.position[seed] += 2e-4 * h.patch->state.normal[seed];
  EXPECT_EQ(h.offer_snapshot(), OfferStatus::kOk);
  for (int i = 0; i < 6; ++i) h.tick();  // 30 ms after the capture
  return (h.last().planned_position_m - test::kBalloonCenter).norm();
}

TEST(ControllerPrediction, AVertexsLoneJitterIsSharedWithItsNeighbours) {
  const double as_captured = lone_jitter_shift(6, 0.0);
  const double raw = lone_jitter_shift(0, 0.1) - as_captured;
  const double smoothed = lone_jitter_shift(6, 0.1) - as_captured;
  // Raw: the time weight · 0.2 mm / 33 ms · the snapshot's age (25–30 ms) ahead of the surface.
  const double w = ControllerConfig{}.velocity_smoothing;
  EXPECT_GT(raw, 0.8 * w * 2e-4 / 0.0333 * 0.025);
  EXPECT_LT(raw, 1.2 * w * 2e-4 / 0.0333 * 0.030);
  EXPECT_GT(smoothed, 0.0);
  EXPECT_LT(smoothed, 0.25 * raw);
}

TEST(ControllerPrediction, TheVelocityEstimateRestartsOnAJumpAndOnANewSession) {
  ControllerHarness h(quiet_config());
  start_tracking(h);
  const geo::Vec3 before = h.last().planned_position_m;
  // A 5 cm jump between two snapshots 33 ms apart is a tracking jump (1.5 m/s, above
  // max_surface_speed), not motion: nothing is predicted from it. (Taken as motion it would put
  // the point centimetres off for the next snapshots.)
  for (std::uint32_t v = 0; v < h.patch->state.vertex_count; ++v)
    h.patch->state.position[v].z() += 0.05;
  h.run(0.2, kSnapshotPeriodNs);
  ASSERT_EQ(h.controller->mode(), Mode::kTracking);
  EXPECT_NEAR((h.last().planned_position_m - before).z(), 0.05, 1e-5);
  // A new session starts without a velocity: its first snapshot, 1 mm higher 33 ms after the
  // last one of the old session (3 cm/s), predicts nothing.
  h.patch->topology.session_id = 2;
  h.offer_topology();
  for (std::uint32_t v = 0; v < h.patch->state.vertex_count; ++v)
    h.patch->state.position[v].z() += 0.001;
  ASSERT_EQ(h.offer_snapshot(), OfferStatus::kOk);
  for (int i = 0; i < 6; ++i) h.tick();  // the snapshot is 30 ms old
  EXPECT_NEAR((h.last().planned_position_m - before).z(), 0.051, 1e-5);
}

TEST(ControllerSafety, DesiredPoseIsClampedIntoTheWorkspaceBox) {
  ControllerConfig c = quiet_config();
  c.safety.workspace_max_m[2] = 0.19;  // the track runs at z ≈ 0.21
  ControllerHarness h(c);
  ASSERT_EQ(h.controller->set_task(circle_task()), OfferStatus::kOk);
  h.offer_topology();
  h.run(1.0, kSnapshotPeriodNs);
  EXPECT_GT(h.controller->counters().workspace_clamps, 0u);
  EXPECT_LE(h.last().desired_position_m.z(), 0.19 + 1e-12);
}

TEST(ControllerSafety, DesiredStepPerTickIsBounded) {
  ControllerHarness h(quiet_config());
  start_tracking(h);
  // The surface jumps 1 cm outwards in one snapshot.
  for (std::uint32_t v = 0; v < h.patch->state.vertex_count; ++v)
    h.patch->state.position[v].z() += 0.01;
  const geo::Vec3 before = h.last().desired_position_m;
  ASSERT_EQ(h.offer_snapshot(), OfferStatus::kOk);
  h.tick();
  const SafetyConfig s;
  EXPECT_NEAR((h.last().desired_position_m - before).norm(), s.max_step_m, 2e-4);
  EXPECT_GT(h.controller->counters().step_limits, 0u);
  h.run(0.1, kSnapshotPeriodNs);
  EXPECT_NEAR((h.last().desired_position_m - h.last().planned_position_m).norm(), 0.0, 1e-9);
}

TEST(ControllerSafety, ContactForceIsBoundedAlongTheNormal) {
  ControllerConfig c;
  c.safety.contact_force_limit_n = 5.0;
  ControllerHarness h(c);
  h.offer_topology();
  ASSERT_EQ(h.controller->set_task(circle_task(-0.03)), OfferStatus::kOk);  // 6 cm below the tool
  h.run(3.0, kSnapshotPeriodNs);
  EXPECT_GT(h.controller->counters().contact_force_limits, 0u);
  EXPECT_NEAR(h.last().contact_force_n, 5.0, 1e-9);
  // The commanded Σd sits 5 N / k_z below the tool along the normal (the tool does not move).
  const StiffnessGains g;
  const geo::Vec3 n = h.last().normal;
  const double depth = -n.dot(h.last().desired_position_m - h.last().tool_position_m);
  EXPECT_NEAR(depth, 5.0 / g.k_translation_n_per_m.z(), 2e-3);
}

TEST(ControllerSafety, TorqueAndTorqueRateAreLimited) {
  ControllerConfig c = quiet_config();
  c.safety.torque_limit_fraction = 0.05;
  c.safety.torque_rate_limit_nm_per_s = 20.0;  // 0.1 N·m per tick
  ControllerHarness h(c);
  ASSERT_EQ(h.controller->set_task(circle_task()), OfferStatus::kOk);
  h.offer_topology();
  const robot::JointVector effort = test::arm_model().effort_limits_nm();
  std::array<double, proto::kMaxJoints> prev{};
  double worst_rate = 0.0;
  bool within = true;
  for (int i = 0; i < 400; ++i) {
    if (i % 7 == 0) (void)h.offer_snapshot();
    h.tick();
    const Telemetry& t = h.last();
    for (std::size_t j = 0; j < t.joint_count; ++j) {
      worst_rate = std::max(worst_rate, std::abs(t.tau_nm[j] - prev[j]));
      if (std::abs(t.tau_nm[j]) > 0.05 * effort[static_cast<Eigen::Index>(j)] + 1e-12)
        within = false;
      prev[j] = t.tau_nm[j];
    }
  }
  EXPECT_TRUE(within);
  EXPECT_LE(worst_rate, 0.1 + 1e-12);
  EXPECT_GT(h.controller->counters().torque_limits, 0u);
  EXPECT_GT(h.controller->counters().torque_rate_limits, 0u);
}

TEST(ControllerInputs, NonFiniteAndInconsistentInputsAreRejectedAndCounted) {
  ControllerHarness h(quiet_config());
  EXPECT_EQ(h.offer_snapshot(), OfferStatus::kNoTopology);
  geo::PatchTopology bad_topology = h.patch->topology;
  bad_topology.uv_scs[3].x() = std::numeric_limits<double>::quiet_NaN();
  std::string error;
  EXPECT_EQ(h.controller->offer_topology(bad_topology, &error), OfferStatus::kInvalid);
  EXPECT_NE(error.find("rejected"), std::string::npos) << error;
  start_tracking(h, 1.0);
  const std::uint64_t used = h.controller->counters().snapshots_used;

  geo::PatchState bad = h.patch->state;
  bad.position[5].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(h.controller->offer_snapshot(bad, h.now_ns, 1000, 1), OfferStatus::kInvalid);
  bad = h.patch->state;
  bad.normal[2] *= 2.0;  // not a unit vector
  EXPECT_EQ(h.controller->offer_snapshot(bad, h.now_ns, 1001, 1), OfferStatus::kInvalid);
  bad = h.patch->state;
  bad.vertex_count += 1;
  EXPECT_EQ(h.controller->offer_snapshot(bad, h.now_ns, 1002, 1), OfferStatus::kInvalid);
  EXPECT_EQ(h.controller->offer_snapshot(h.patch->state, h.now_ns, 1003, 77),
            OfferStatus::kWrongSession);
  Task nan_task = circle_task();
  nan_task.offset.rate_m_per_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(h.controller->set_task(nan_task, &error), OfferStatus::kInvalid);
  EXPECT_NE(error.find("offset profile"), std::string::npos) << error;

  const ProducerCounters pc = h.controller->producer_counters();
  EXPECT_EQ(pc.topologies_rejected, 1u);
  EXPECT_EQ(pc.snapshots_rejected, 4u);  // no topology + three invalid states
  EXPECT_EQ(pc.snapshots_wrong_session, 1u);
  EXPECT_EQ(pc.tasks_rejected, 1u);
  // The controller went on with what it had.
  h.tick();
  EXPECT_EQ(h.controller->counters().snapshots_used, used);
  EXPECT_EQ(h.controller->mode(), Mode::kTracking);
  EXPECT_EQ(h.controller->counters().task_swaps, 1u);
}

TEST(ControllerFault, CanTimeoutFaultsWithDampingFramesAndClearsOnRequest) {
  ControllerHarness h(quiet_config());
  start_tracking(h, 1.0);
  h.actuators->motor(2).silent = true;
  const SafetyConfig s;
  const std::int64_t silent_since = h.now_ns;
  while (h.tick() != Mode::kFault)
    ASSERT_LT(h.now_ns - silent_since, rt::kNsPerSecond);
  // The joint fell silent after its last reply (one period before silent_since); FAULT comes at
  // the first tick where that reply is older than can_timeout.
  EXPECT_LE(h.now_ns - silent_since,
            rt::s_to_ns(s.can_timeout_s) + 2 * ControllerHarness::kPeriodNs);
  EXPECT_EQ(h.controller->fault_cause(), FaultCause::kCanTimeout);
  h.run(0.1, kSnapshotPeriodNs);
  EXPECT_EQ(h.controller->mode(), Mode::kFault);
  for (std::size_t j = 0; j < h.joints->joint_count(); ++j) {
    const proto::mit::Command& cmd = h.actuators->motor(j).last_command;
    EXPECT_EQ(cmd.kp_nm_rad, 0.0) << j;
    EXPECT_NEAR(cmd.t_nm, 0.0, 0.01) << j;  // quantisation of the 12-bit torque field
    EXPECT_NEAR(cmd.kd_nm_s_rad, s.fault_damping_nm_s_per_rad, 0.005) << j;
  }
  // Clearing is refused while the feedback is stale…
  h.controller->request_mode(ModeRequest::kClearFault);
  h.tick();
  EXPECT_EQ(h.controller->mode(), Mode::kFault);
  // …and accepted once it is fresh again.
  h.actuators->motor(2).silent = false;
  h.tick();
  h.tick();
  h.controller->request_mode(ModeRequest::kClearFault);
  h.run(1.0, kSnapshotPeriodNs);
  EXPECT_EQ(h.controller->mode(), Mode::kTracking);
  EXPECT_EQ(h.controller->counters().faults, 1u);
}

TEST(ControllerFault, ActuatorsThatNeverAnswerFaultAfterTheGrace) {
  ControllerHarness h(quiet_config());
  for (std::size_t j = 0; j < h.joints->joint_count(); ++j)
    h.actuators->motor(j).silent = true;
  int ticks = 0;
  while (h.tick() != Mode::kFault && ticks < 1000)
    ++ticks;
  const SafetyConfig s;
  EXPECT_EQ(ticks, static_cast<int>(std::llround(s.can_timeout_s / 0.005)) + 1);
  EXPECT_EQ(h.controller->fault_cause(), FaultCause::kCanTimeout);
}

TEST(ControllerFault, FailedSendsFaultAfterTheConfiguredCount) {
  ControllerConfig c = quiet_config();
  c.safety.can_timeout_s = 5.0;  // so that the send failures, not the silence, fault first
  c.safety.bus_send_fault_ticks = 20;
  ControllerHarness h(c);
  start_tracking(h, 1.0);
  h.pair.b->close();  // the actuators' end goes away: every send fails
  int ticks = 0;
  while (h.tick() != Mode::kFault && ticks < 1000)
    ++ticks;
  EXPECT_EQ(ticks, 19);  // the 20th failed tick faults
  EXPECT_EQ(h.controller->fault_cause(), FaultCause::kBusSend);
  EXPECT_GE(h.controller->counters().bus_send_failures, 20u);
}

TEST(ControllerTopology, SwapWhileTickingReinitialisesWithoutStoppingTheLoop) {
  IMP_SKIP_UNLESS_THREADS_START();
  ControllerHarness h(quiet_config());
  start_tracking(h, 1.0);
  // Session 2: a larger sphere (R = 11 cm), offered from another thread while the loop ticks.
  auto next = test::make_sphere_cap_patch(0.11, 0.045, 0.005, test::kBalloonCenter);
  next->topology.session_id = 2;
  std::atomic<bool> offered{false};
  std::thread producer([&] {
    EXPECT_EQ(h.controller->offer_topology(next->topology), OfferStatus::kOk);
    offered = true;
  });
  while (!offered) h.tick();
  producer.join();
  EXPECT_EQ(h.tick(), Mode::kWaitTopology);
  EXPECT_EQ(h.offer_snapshot(), OfferStatus::kWrongSession);  // session 1 is over
  const std::uint64_t commands = h.actuators->motor(0).commands;
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(h.tick(), Mode::kWaitTopology);
  EXPECT_EQ(h.actuators->motor(0).commands, commands + 20);  // commands never stopped
  h.patch = std::move(next);
  geo::Vec3 prev = h.last().desired_position_m;
  double worst = 0.0;
  for (int i = 0; i < 600; ++i) {
    if (i % 7 == 0) {
      ASSERT_EQ(h.offer_snapshot(), OfferStatus::kOk);
    }
    h.tick();
    if (h.last().blending) worst = std::max(worst, (h.last().desired_position_m - prev).norm());
    prev = h.last().desired_position_m;
  }
  EXPECT_EQ(h.controller->mode(), Mode::kTracking);
  EXPECT_EQ(h.controller->counters().topology_swaps, 2u);
  EXPECT_EQ(h.last().session_id, 2u);
  EXPECT_LE(worst, ModeConfig{}.blend_step_m + 1e-12);
  EXPECT_NEAR((h.last().desired_position_m - test::kBalloonCenter).norm(), 0.11 + 0.03, 2e-4);
}

TEST(ControllerTeach, GravityCompensationRecordsTheToolPathAsAnScsTask) {
  ControllerHarness h(quiet_config());
  start_tracking(h, 1.0);
  h.controller->request_mode(ModeRequest::kTeach);
  const geo::Vec3 top = test::kBalloonCenter + geo::Vec3(0, 0, 0.13);
  const robot::JointVector q0 = test::joints_for(top, {0, 0, -1});
  const robot::JointVector q1 = test::joints_for(top + geo::Vec3(0.02, 0.0, -0.002), {0, 0, -1});
  // 2 s of a hand guiding the arm from q0 to q1.
  const int n = 400;
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    h.set_joints(q0 + s * (q1 - q0));
    if (i % 7 == 0) (void)h.offer_snapshot();
    EXPECT_EQ(h.tick(), Mode::kTeach);
  }
  // Gravity compensation only: τ = g(q) − D q̇ (q̇ = 0 in this fake) once the rate limit let it.
  robot::RobotWorkspace ws(test::arm_model());
  const robot::JointVector q_end = q0 + (static_cast<double>(n - 1) / n) * (q1 - q0);
  ASSERT_EQ(robot::forward_kinematics(test::arm_model(), q_end, ws), robot::RobotStatus::kOk);
  ASSERT_EQ(robot::gravity_torques(test::arm_model(), ws), robot::RobotStatus::kOk);
  for (Eigen::Index j = 0; j < q_end.size(); ++j)
    EXPECT_NEAR(h.last().tau_nm[static_cast<std::size_t>(j)], ws.tau_gravity_nm[j], 1e-3) << j;

  h.controller->request_mode(ModeRequest::kTrack);
  h.run(0.05, kSnapshotPeriodNs);
  EXPECT_NE(h.controller->mode(), Mode::kTeach);
  EXPECT_GE(h.controller->teach_sample_count(), 95u);  // 2 s at 50 Hz
  Task replay;
  ASSERT_EQ(h.controller->teach_to_task(circle_task(), replay), "");
  EXPECT_EQ(replay.space, geo::Space::kScs);
  EXPECT_NEAR(replay.path.duration_s, 2.0, 0.05);
  // Replayed on the same surface, the task reproduces the recorded tool positions.
  PlannerState ps;
  Plan first, last;
  ASSERT_NE(plan(h.patch->view(), replay, 0.0, ps, first), PlanStatus::kNonFinite);
  ASSERT_NE(plan(h.patch->view(), replay, replay.path.duration_s, ps, last),
            PlanStatus::kNonFinite);
  ASSERT_EQ(robot::forward_kinematics(test::arm_model(), q0, ws), robot::RobotStatus::kOk);
  EXPECT_NEAR((first.desired.position - ws.T_base_tool.translation()).norm(), 0.0, 1e-4);
  ASSERT_EQ(robot::forward_kinematics(test::arm_model(), q_end, ws), robot::RobotStatus::kOk);
  EXPECT_NEAR((last.desired.position - ws.T_base_tool.translation()).norm(), 0.0, 5e-4);
}

TEST(ControllerTelemetry, EveryTickLeavesThroughTheRingInOrder) {
  ControllerHarness h(quiet_config());
  h.offer_topology();
  h.run(1.0, kSnapshotPeriodNs);
  Telemetry t;
  std::int64_t prev = 0;
  std::size_t count = 0;
  while (h.controller->pop_telemetry(t)) {
    EXPECT_GT(t.now_ns, prev);
    prev = t.now_ns;
    ++count;
    EXPECT_GE(t.compute_ns, 0);
  }
  EXPECT_EQ(count, 200u);
  EXPECT_EQ(h.controller->compute_histogram().count(), 200u);
  EXPECT_EQ(h.controller->telemetry_dropped(), 0u);
}

TEST(ControllerConfigFile, BadValuesAreReportedByKey) {
  ControllerConfig c;
  const auto bind_all = [&](config::Section& s) {
    s.table(
        "controller", [&](config::Section& t) { bind(t, c); }, "");
  };
  EXPECT_NO_THROW(
      config::load_string("[controller.modes]\nstale_after = 0.2\n", "a.toml", bind_all));
  EXPECT_DOUBLE_EQ(c.modes.stale_after_s, 0.2);
  try {
    config::load_string("[controller.modes]\nstale_after = 2.0\nhold_after = 1.0\n", "b.toml",
                        bind_all);
    ADD_FAILURE() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hold_after"), std::string::npos) << e.what();
  }
  EXPECT_THROW(config::load_string("[controller.safety]\ncan_timeot = 0.1\n", "c.toml", bind_all),
               config::ConfigError);
  ControllerConfig bad;
  bad.safety.workspace_min_m[0] = 1.0;
  EXPECT_THROW(ControllerHarness h(bad), std::invalid_argument);
}

// The loop holds a CPU wake-up latency request (PM QoS) while it runs and drops it when it stops.
// Where /dev/cpu_dma_latency cannot be written (not root), the failure is reported, not fatal.
std::int32_t cpu_latency_target_us() {
  std::int32_t v = -1;
  if (FILE* f = std::fopen("/dev/cpu_dma_latency", "rb")) {
    if (std::fread(&v, sizeof v, 1, f) != 1) v = -1;
    std::fclose(f);
  }
  return v;
}

TEST(RealtimeLoop, HoldsTheCpuLatencyRequestOnlyWhileItRuns) {
  IMP_SKIP_UNLESS_THREADS_START();
  ControllerHarness h;
  RealtimeConfig rc;
  rc.cpu_latency_us = 7;  // a value no other process is likely to be asking for
  const std::int32_t before = cpu_latency_target_us();
  {
    RealtimeLoop loop(*h.controller, rc);
    ASSERT_EQ(loop.start(), "");
    if (loop.report().cpu_latency_us < 0) {
      EXPECT_FALSE(::geteuid() == 0 && ::access("/dev/cpu_dma_latency", W_OK) == 0)
          << "root with a writable /dev/cpu_dma_latency, yet: " << loop.report().notes;
      EXPECT_NE(loop.report().notes.find("/dev/cpu_dma_latency"), std::string::npos)
          << loop.report().notes;
      GTEST_SKIP() << "cannot request a CPU latency here: " << loop.report().notes;
    }
    EXPECT_EQ(loop.report().cpu_latency_us, 7);
    if (before >= 0) {
      EXPECT_LE(cpu_latency_target_us(), 7);  // the smallest request wins
    }
    loop.stop();
  }
  if (before >= 0) {
    EXPECT_EQ(cpu_latency_target_us(), before) << "the request outlived the loop";
  }
  RealtimeConfig enforced;
  enforced.cpu_latency_us = 7;
  enforced.enforce_cpu_latency = true;
  RealtimeLoop again(*h.controller, enforced);
  EXPECT_EQ(again.start(), "");
  again.stop();
}

TEST(RealtimeLoop, FirstDeadlineFallsOnTheConfiguredPhase) {
  constexpr std::int64_t kPeriod = 5'000'000;
  EXPECT_EQ(first_deadline_ns(12'345'678, kPeriod, -1), 12'345'678 + kPeriod);  // unaligned
  EXPECT_EQ(first_deadline_ns(12'345'678, kPeriod, 2'500'000), 12'500'000);
  EXPECT_EQ(first_deadline_ns(12'345'678, kPeriod, 0), 15'000'000);
  EXPECT_EQ(first_deadline_ns(12'500'000, kPeriod, 2'500'000), 17'500'000);  // strictly after
  EXPECT_EQ(first_deadline_ns(14'999'999, kPeriod, 0), 15'000'000);
}

TEST(RealtimeLoop, RefusesAPhaseNotShorterThanThePeriod) {
  ControllerHarness h;
  RealtimeConfig rc;
  rc.phase_us = 5000;  // the harness ticks at 200 Hz
  RealtimeLoop loop(*h.controller, rc);
  const std::string error = loop.start();
  EXPECT_NE(error.find("phase_us"), std::string::npos) << error;
  EXPECT_FALSE(loop.running());
}

// Every tick of a phased loop wakes at its phase of the period, plus its wake-up latency: the
// median over a run stays within 1 ms of the phase asked for, for two phases 2.5 ms apart (an
// unaligned loop would land anywhere in the 5 ms period).
TEST(RealtimeLoop, TicksAtTheConfiguredPhaseOfThePeriod) {
  IMP_SKIP_UNLESS_THREADS_START();
  constexpr std::int64_t kPeriod = 5'000'000;
  for (const std::int64_t phase_us : {1000, 3500}) {
    ControllerHarness h;
    RealtimeConfig rc;
    rc.phase_us = phase_us;
    RealtimeLoop loop(*h.controller, rc);
    ASSERT_EQ(loop.start(), "");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    loop.stop();
    std::vector<std::int64_t> offsets;
    Telemetry t;
    while (h.controller->pop_telemetry(t)) {
      offsets.push_back(((t.now_ns - phase_us * 1000) % kPeriod + kPeriod) % kPeriod);
    }
    ASSERT_GE(offsets.size(), 20u) << "phase " << phase_us << " µs";
    const auto middle = offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2);
    std::nth_element(offsets.begin(), middle, offsets.end());
    EXPECT_LT(*middle, 1'000'000) << "phase " << phase_us << " µs: median tick " << *middle
                                  << " ns after it";
  }
}

}  // namespace
}  // namespace imp::control
