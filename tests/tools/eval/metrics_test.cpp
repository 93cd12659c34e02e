// Metrics of DESIGN.md §8 on synthetic samples whose errors are known exactly.
#include "tools/eval/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace imp::eval {
namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector3d kCentre(0.26, 0.025, 0.08);

Eigen::Vector3d on_sphere(double r, double theta, double phi) {
  return kCentre + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                       std::sin(theta) * std::sin(phi), std::cos(theta));
}

/// A DCS sample on the circle of geodesic radius `s` at azimuth `phi`, radius R, offset d.
Sample dcs_sample(double t, double R, double s, double phi, double d) {
  Sample x;
  x.t_s = t;
  x.radius_m = R;
  x.centre_m = kCentre;
  x.uv_m = Eigen::Vector2d(s * std::cos(phi), s * std::sin(phi));
  x.space = Space::kDcs;
  x.offset_m = d;
  return x;
}

/// A pose at spherical (r, θ, φ) whose axis points at the centre, tilted by `tilt` about a
/// tangent direction.
ToolPose pose_at(double r, double theta, double phi, double tilt = 0.0) {
  ToolPose p;
  p.tip_m = on_sphere(r, theta, phi);
  const Eigen::Vector3d inward = (kCentre - p.tip_m).normalized();
  const Eigen::Vector3d tangent(-std::sin(phi), std::cos(phi), 0.0);
  p.axis = std::cos(tilt) * inward + std::sin(tilt) * tangent;
  return p;
}

TEST(Spherical, FollowsIsoConventionAboutTheCentre) {
  const Spherical s = to_spherical(on_sphere(0.12, 0.3, -2.0), kCentre);
  EXPECT_NEAR(s.r, 0.12, 1e-15);
  EXPECT_NEAR(s.theta, 0.3, 1e-14);
  EXPECT_NEAR(s.phi, -2.0, 1e-14);
  EXPECT_NEAR(to_spherical(kCentre + Eigen::Vector3d(0, 0, 0.1), kCentre).theta, 0.0, 1e-15);
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-15);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-15);
}

TEST(GroundTruth, DcsTruthPreservesGeodesicDistance) {
  const Sample s = dcs_sample(0.0, 0.105, 0.025, 0.7, 0.03);
  GroundTruth g;
  ASSERT_EQ(ground_truth(s, {}, g), Rejection::kNone);
  EXPECT_NEAR(g.target.r, 0.135, 1e-15);
  EXPECT_NEAR(g.target.theta, 0.025 / 0.105, 1e-15);
  EXPECT_NEAR(g.target.phi, 0.7, 1e-15);
  EXPECT_TRUE(g.phi_counted);
  EXPECT_NEAR((g.point_m - on_sphere(0.135, 0.025 / 0.105, 0.7)).norm(), 0.0, 1e-15);
}

TEST(GroundTruth, ScsTruthIsTheMaterialPointsAngles) {
  Sample s = dcs_sample(0.0, 0.11, 0.0, 0.0, 0.03);
  s.space = Space::kScs;
  s.uv_m = Eigen::Vector2d(0.02, 0.0);  // ignored for SCS
  s.material_point_m = on_sphere(0.11, 0.2, 1.0);
  GroundTruth g;
  ASSERT_EQ(ground_truth(s, {}, g), Rejection::kNone);
  EXPECT_NEAR(g.target.theta, 0.2, 1e-14);
  EXPECT_NEAR(g.target.phi, 1.0, 1e-14);
  EXPECT_NEAR(g.target.r, 0.14, 1e-15);
}

TEST(Metrics, PerfectPoseHasZeroErrors) {
  std::vector<Sample> samples;
  for (int i = 0; i < 50; ++i) {
    const double R = 0.10 + 0.005 * (1 - std::cos(i * 0.1));
    const double phi = -kPi + 2 * kPi * i / 50.0;
    Sample s = dcs_sample(i * 0.005, R, 0.025, phi, 0.03);
    s.poses[0] = pose_at(R + 0.03, 0.025 / R, phi);
    samples.push_back(s);
  }
  const RunMetrics m = evaluate_run(samples);
  const TrackMetrics& imp = m.track(Track::kImp);
  EXPECT_EQ(imp.r_m.count, 50u);
  EXPECT_LT(imp.r_m.rmse, 1e-14);
  EXPECT_LT(imp.theta_rad.rmse, 1e-12);
  EXPECT_LT(imp.phi_rad.rmse, 1e-12);
  EXPECT_LT(imp.angle_rad.rmse, 1e-7);
  EXPECT_TRUE(m.track(Track::kRobot).empty());
}

TEST(Metrics, KnownOffsetsGiveExactRmseMeanAndStd) {
  // r errors alternate +2 mm / −1 mm → mean 0.5 mm, std 1.5 mm, rmse sqrt(2.5) mm.
  // θ error constant +0.01 rad; φ error constant −0.02 rad; axis tilted 0.03 rad.
  std::vector<Sample> samples;
  for (int i = 0; i < 40; ++i) {
    const double R = 0.1;
    const double phi = 0.5 + 0.01 * i;
    Sample s = dcs_sample(i * 0.005, R, 0.025, phi, 0.03);
    const double dr = (i % 2 == 0) ? 0.002 : -0.001;
    s.poses[static_cast<std::size_t>(Track::kRobot)] =
        pose_at(R + 0.03 + dr, 0.25 + 0.01, phi - 0.02, 0.03);
    samples.push_back(s);
  }
  const RunMetrics m = evaluate_run(samples);
  const TrackMetrics& robot = m.track(Track::kRobot);
  EXPECT_NEAR(robot.r_m.mean, 0.0005, 1e-12);
  EXPECT_NEAR(robot.r_m.std, 0.0015, 1e-12);
  EXPECT_NEAR(robot.r_m.rmse, std::sqrt(2.5e-6), 1e-12);
  EXPECT_NEAR(robot.theta_rad.mean, 0.01, 1e-12);
  EXPECT_NEAR(robot.theta_rad.std, 0.0, 1e-9);
  EXPECT_NEAR(robot.phi_rad.rmse, 0.02, 1e-12);
  EXPECT_NEAR(robot.phi_rad.mean, -0.02, 1e-12);
  EXPECT_TRUE(m.track(Track::kImp).empty());
}

TEST(Metrics, AngleIsTheTiltFromTheTrueInwardNormal) {
  std::vector<Sample> samples;
  for (int i = 0; i < 10; ++i) {
    Sample s = dcs_sample(i * 0.005, 0.1, 0.025, 0.1 * i, 0.03);
    s.poses[0] = pose_at(0.13, 0.25, 0.1 * i, 0.03);
    s.poses[3] = pose_at(0.13, 0.25, 0.1 * i, i % 2 ? 0.01 : 0.05);
    samples.push_back(s);
  }
  const RunMetrics m = evaluate_run(samples);
  EXPECT_NEAR(m.track(Track::kImp).angle_rad.mean, 0.03, 1e-12);
  EXPECT_NEAR(m.track(Track::kImp).angle_rad.std, 0.0, 1e-9);
  EXPECT_NEAR(m.track(Track::kRobot).angle_rad.mean, 0.03, 1e-12);
  EXPECT_NEAR(m.track(Track::kRobot).angle_rad.std, 0.02, 1e-12);
  EXPECT_LT(m.track(Track::kImp).r_m.rmse, 1e-14);
}

TEST(Metrics, PhiAcrossTheBranchCutIsWrapped) {
  std::vector<Sample> samples = {dcs_sample(0, 0.1, 0.025, kPi - 0.005, 0.03)};
  samples[0].poses[0] = pose_at(0.13, 0.25, -kPi + 0.005);
  const RunMetrics m = evaluate_run(samples);
  EXPECT_NEAR(m.track(Track::kImp).phi_rad.mean, 0.01, 1e-12);
}

TEST(Metrics, PhiNearThePoleIsNotCounted) {
  MetricsOptions options;
  options.min_theta_for_phi_rad = 0.1;
  std::vector<Sample> samples = {dcs_sample(0, 0.1, 0.005, 0.0, 0.03),   // θ* = 0.05
                                 dcs_sample(1, 0.1, 0.025, 0.0, 0.03)};  // θ* = 0.25
  samples[0].poses[0] = pose_at(0.13, 0.05, 1.0);  // φ off by 1 rad: must be ignored
  samples[1].poses[0] = pose_at(0.13, 0.25, 0.1);
  const RunMetrics m = evaluate_run(samples, options);
  EXPECT_EQ(m.phi_skipped_near_pole, 1u);
  EXPECT_EQ(m.track(Track::kImp).phi_rad.count, 1u);
  EXPECT_NEAR(m.track(Track::kImp).phi_rad.mean, 0.1, 1e-12);
  EXPECT_EQ(m.track(Track::kImp).r_m.count, 2u);
}

TEST(Metrics, BadSamplesAreCountedNotEvaluated) {
  std::vector<Sample> samples(4, dcs_sample(0, 0.1, 0.025, 0.0, 0.03));
  for (auto& s : samples) s.poses[0] = pose_at(0.13, 0.25, 0.0);
  samples[0].radius_m = std::nan("");
  samples[1].radius_m = -0.1;
  samples[2].space = Space::kScs;  // no material point
  samples[3].poses[0]->axis = Eigen::Vector3d::Zero();
  const RunMetrics m = evaluate_run(samples);
  EXPECT_EQ(m.rejected_non_finite, 1u);
  EXPECT_EQ(m.rejected_bad_radius, 1u);
  EXPECT_EQ(m.rejected_missing_material_point, 1u);
  EXPECT_EQ(m.track(Track::kImp).invalid_poses, 1u);
  EXPECT_EQ(m.track(Track::kImp).r_m.count, 0u);
}

TEST(Metrics, PerSampleErrorsMatchTheRun) {
  std::vector<Sample> samples = {dcs_sample(0.25, 0.1, 0.025, 0.3, 0.03)};
  samples[0].poses[1] = pose_at(0.135, 0.25, 0.3);
  const auto rows = per_sample_errors(samples);
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_TRUE(rows[0].errors[1]);
  EXPECT_NEAR(rows[0].errors[1]->r_m, 0.005, 1e-14);
  EXPECT_FALSE(rows[0].errors[0]);
  EXPECT_DOUBLE_EQ(rows[0].t_s, 0.25);
}

TEST(PointTracking, ErrorIsTipMinusPointPlusOffset) {
  std::vector<Sample> samples;
  for (int i = 0; i < 20; ++i) {
    Sample s = dcs_sample(i * 0.01, 0.1 + 0.0005 * i, 0, 0, 0.03);
    s.space = Space::kScs;
    s.material_point_m = on_sphere(s.radius_m, 0.1, 0.4);
    ToolPose p = pose_at(s.radius_m + 0.03, 0.1, 0.4);
    p.tip_m += Eigen::Vector3d(0.001, (i % 2 ? 1 : -1) * 0.002, 0.0);
    s.poses[static_cast<std::size_t>(Track::kRobot)] = p;
    samples.push_back(s);
  }
  const PointTrackingMetrics m = evaluate_point_tracking(samples, Track::kRobot);
  EXPECT_EQ(m.samples, 20u);
  EXPECT_NEAR(m.axis_m[0].mean, 0.001, 1e-12);
  EXPECT_NEAR(m.axis_m[0].std, 0.0, 1e-9);
  EXPECT_NEAR(m.axis_m[1].mean, 0.0, 1e-12);
  EXPECT_NEAR(m.axis_m[1].std, 0.002, 1e-12);
  EXPECT_NEAR(m.axis_m[2].rmse, 0.0, 1e-12);
}

std::vector<ForceSample> ramp(double slope, double contact_offset, double ripple = 0.0) {
  std::vector<ForceSample> out;
  for (int i = 0; i <= 100; ++i) {
    ForceSample f;
    f.t_s = i * 0.1;
    f.offset_m = 0.01 - 0.07 * i / 100.0;  // +1 cm → −6 cm
    f.in_contact = f.offset_m < contact_offset;
    f.force_n =
        f.in_contact ? slope * (contact_offset - f.offset_m) * (1.0 + ripple * (i % 2)) : 0.0;
    out.push_back(f);
  }
  return out;
}

TEST(ForceBand, FitsTheStillLines) {
  const ForceLine l = fit_force_line(ramp(100.0, 0.0));
  EXPECT_NEAR(l.slope_n_per_m, 100.0, 1e-9);
  EXPECT_NEAR(l.intercept_n, 0.0, 1e-9);
}

TEST(ForceBand, DeformingRunBetweenTheStillLinesPasses) {
  const auto a = ramp(80.0, 0.0), b = ramp(120.0, 0.0), d = ramp(100.0, 0.0, 0.15);
  const ForceBandResult r = check_force_band(a, b, d, 20.0, 0.0);
  EXPECT_GT(r.samples_checked, 50u);
  EXPECT_EQ(r.outside_band, 0u);
  EXPECT_FALSE(r.contact_lost_after_made);
  EXPECT_TRUE(r.passed());
}

TEST(ForceBand, DetectsExcessForceLostContactAndLimit) {
  const auto a = ramp(80.0, 0.0), b = ramp(120.0, 0.0);
  auto d = ramp(150.0, 0.0);
  d[60].in_contact = false;
  const ForceBandResult r = check_force_band(a, b, d, 8.0, 0.0);
  EXPECT_GT(r.outside_band, 10u);
  EXPECT_NEAR(r.max_excess_n, 30.0 * 0.06, 1e-9);
  EXPECT_TRUE(r.contact_lost_after_made);
  EXPECT_TRUE(r.above_limit);
  EXPECT_FALSE(r.passed());
}

TEST(ForceBand, ABreakWhileGrazingAtAPositiveOffsetIsCountedNotFailed) {
  const auto a = ramp(80.0, 0.0), b = ramp(120.0, 0.0);
  auto d = ramp(100.0, 0.0);
  // The first contact is made at a planned offset just above zero and broken again there (the
  // breathing surface touched on the approach), then pressing keeps it.
  std::size_t first = 0;
  while (d[first].offset_m >= 0.0) ++first;
  ASSERT_GE(first, 2u);
  d[first - 2].in_contact = true;
  d[first - 2].force_n = 0.01;
  const ForceBandResult r = check_force_band(a, b, d, 20.0, 0.0);
  EXPECT_EQ(r.approach_breaks, 1u);
  EXPECT_FALSE(r.contact_lost_after_made);
  EXPECT_TRUE(r.passed());
  // The same break while pressing fails.
  auto pressing = ramp(100.0, 0.0);
  pressing[first + 5].in_contact = false;
  pressing[first + 5].force_n = 0.0;
  EXPECT_TRUE(check_force_band(a, b, pressing, 20.0, 0.0).contact_lost_after_made);
}

}  // namespace
}  // namespace imp::eval
