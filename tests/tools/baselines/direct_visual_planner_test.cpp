// DVP / DVPO on synthetic hemispherical clouds with known geometry.
#include "tools/baselines/direct_visual_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "tools/eval/metrics.hpp"

namespace imp::baselines {
namespace {

constexpr double kPi = std::numbers::pi;
const Eigen::Vector3d kCentre(0.26, 0.025, 0.08);
const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();

/// Upper hemisphere of radius R on a 1.5 mm grid in x–y (what a camera above it sees), with
/// optional radial Gaussian noise; points within `hole_radius` (in x–y) of `hole_xy` removed
/// (the robot's shadow).
host::PointCloud hemisphere(double R, double noise_m = 0.0, Eigen::Vector2d hole_xy = {9, 9},
                            double hole_radius = 0.0) {
  host::PointCloud c;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  const double step = 0.0015;
  for (double x = -R; x <= R; x += step) {
    for (double y = -R; y <= R; y += step) {
      const double h2 = R * R - x * x - y * y;
      if (h2 < 0.2 * R * R) continue;  // keep θ < ~63°
      if ((Eigen::Vector2d(x, y) - hole_xy).norm() < hole_radius) continue;
      Eigen::Vector3d p(x, y, std::sqrt(h2));
      p *= (R + noise_m * n(rng)) / R;
      c.points.push_back((kCentre + p).cast<float>());
      c.weights.push_back(1.0f);
    }
  }
  return c;
}

Eigen::Vector3d pole(double R) { return kCentre + Eigen::Vector3d(0, 0, R); }

TEST(DirectVisualPlanner, FitsTheTangentPlaneAtThePole) {
  const host::PointCloud cloud = hemisphere(0.1);
  CanonicalPlane plane;
  ASSERT_EQ(fit_canonical_plane(cloud, pole(0.1), kUp, kX, {}, plane), DvpStatus::kOk);
  EXPECT_GT(plane.normal.z(), 0.9999);
  EXPECT_GT(plane.e_u.x(), 0.9999);
  EXPECT_NEAR(plane.e_v.dot(Eigen::Vector3d::UnitY()), 1.0, 1e-4);
  EXPECT_NEAR((plane.origin_m - pole(0.1)).head<2>().norm(), 0.0, 1e-3);
  EXPECT_GT(plane.points_used, 1000u);
}

TEST(DirectVisualPlanner, MapsThePointStraightDownOntoTheSphere) {
  const double R = 0.1;
  const host::PointCloud cloud = hemisphere(R);
  DirectVisualPlanner dvp(pole(R), kUp, kX);
  for (double phi = 0; phi < 2 * kPi; phi += 0.5) {
    const Eigen::Vector2d uv(0.025 * std::cos(phi), 0.025 * std::sin(phi));
    DvpPose pose;
    ASSERT_EQ(dvp.plan(cloud, uv, 0.03, pose), DvpStatus::kOk);
    // In-plane position within one grid cell of q; on the sphere; normal radial.
    const Eigen::Vector3d rel = pose.surface_point_m - kCentre;
    EXPECT_NEAR((rel.head<2>() - uv).norm(), 0.0, 0.0011);
    EXPECT_NEAR(rel.norm(), R, 1e-6);
    EXPECT_GT(pose.normal.dot(rel.normalized()), std::cos(0.005));
    EXPECT_NEAR((pose.tip_m - pose.surface_point_m - 0.03 * pose.normal).norm(), 0.0, 1e-12);
    EXPECT_NEAR((pose.axis + pose.normal).norm(), 0.0, 1e-12);
    EXPECT_LT(pose.lateral_distance_m, 0.0011);
  }
  EXPECT_EQ(dvp.failures(), 0u);
}

TEST(DirectVisualPlanner, OcclusionMakesTheBaselineFarWorse) {
  // Same noise for both; DVPO's cloud has the robot's shadow over the path point.
  const double R = 0.1;
  const host::PointCloud first = hemisphere(R, 0.0005);
  const Eigen::Vector2d uv(0.025, 0.0);
  const host::PointCloud occluded = hemisphere(R, 0.0005, uv, 0.02);
  DirectVisualPlanner dvp(pole(R), kUp, kX), dvpo(pole(R), kUp, kX);
  DvpPose a, b;
  ASSERT_EQ(dvp.plan(first, uv, 0.03, a), DvpStatus::kOk);
  ASSERT_EQ(dvpo.plan(first, uv, 0.03, b), DvpStatus::kOk);  // first frame: no robot yet
  ASSERT_EQ(dvpo.plan(occluded, uv, 0.03, b), DvpStatus::kOk);
  EXPECT_GT(b.lateral_distance_m, 0.019);

  // Evaluate both against the DCS ground truth.
  eval::Sample s;
  s.radius_m = R;
  s.centre_m = kCentre;
  s.uv_m = uv;
  s.offset_m = 0.03;
  s.poses[static_cast<std::size_t>(eval::Track::kDvp)] = eval::ToolPose{a.tip_m, a.axis};
  s.poses[static_cast<std::size_t>(eval::Track::kDvpo)] = eval::ToolPose{b.tip_m, b.axis};
  const std::vector<eval::Sample> samples = {s};
  const eval::RunMetrics m = eval::evaluate_run(samples);
  const auto& e_dvp = m.track(eval::Track::kDvp);
  const auto& e_dvpo = m.track(eval::Track::kDvpo);
  // DVP: only the planar-vs-geodesic mismatch (asin(s/R) − s/R ≈ 2.7 mrad) and noise.
  EXPECT_LT(std::abs(e_dvp.theta_rad.mean), 0.006);
  EXPECT_LT(e_dvp.r_m.rmse, 0.002);
  EXPECT_GT(e_dvpo.theta_rad.rmse, 5 * e_dvp.theta_rad.rmse);
  EXPECT_GT(e_dvpo.theta_rad.rmse + e_dvpo.phi_rad.rmse, 0.1);  // 2 cm off at R = 10 cm
}

TEST(DirectVisualPlanner, NoisyCloudGivesNormalErrorsOfTheExpectedSize) {
  const double R = 0.1;
  const host::PointCloud noisy = hemisphere(R, 0.001);
  DirectVisualPlanner dvp(pole(R), kUp, kX);
  double worst = 0.0;
  for (double phi = 0; phi < 2 * kPi; phi += 0.25) {
    DvpPose p;
    ASSERT_EQ(dvp.plan(noisy, {0.025 * std::cos(phi), 0.025 * std::sin(phi)}, 0.03, p),
              DvpStatus::kOk);
    const Eigen::Vector3d radial = (p.surface_point_m - kCentre).normalized();
    worst = std::max(worst, std::acos(std::min(1.0, p.normal.dot(radial))));
  }
  // 1 mm noise over a 1 cm neighbourhood: a few degrees, not tens.
  EXPECT_GT(worst, 0.005);
  EXPECT_LT(worst, 0.2);
}

TEST(DirectVisualPlanner, BadInputIsAStatusNotACrash) {
  host::PointCloud empty;
  DirectVisualPlanner dvp(pole(0.1), kUp, kX);
  DvpPose p;
  EXPECT_EQ(dvp.plan(empty, {0, 0}, 0.03, p), DvpStatus::kEmptyCloud);
  host::PointCloud few;
  few.points = {pole(0.1).cast<float>(), (pole(0.1) + Eigen::Vector3d(0.001, 0, 0)).cast<float>()};
  EXPECT_EQ(dvp.plan(few, {0, 0}, 0.03, p), DvpStatus::kTooFewPoints);
  host::PointCloud line;
  for (int i = 0; i < 20; ++i) {
    line.points.push_back((pole(0.1) + Eigen::Vector3d(0.001 * i, 0, 0)).cast<float>());
  }
  EXPECT_EQ(dvp.plan(line, {0, 0}, 0.03, p), DvpStatus::kDegenerate);
  EXPECT_EQ(dvp.failures(), 3u);
  EXPECT_FALSE(dvp.has_plane());
  // A NaN point among good ones is skipped.
  host::PointCloud good = hemisphere(0.1);
  good.points[10] = Eigen::Vector3f(NAN, 0, 0);
  EXPECT_EQ(dvp.plan(good, {std::nan(""), 0.0}, 0.03, p), DvpStatus::kDegenerate);
  EXPECT_EQ(dvp.plan(good, {0.01, 0.0}, 0.03, p), DvpStatus::kOk);
  EXPECT_TRUE(p.tip_m.allFinite());
}

}  // namespace
}  // namespace imp::baselines
