// Canonical-space paths: exact sampling of lines and arcs, the builders' shapes, and the
// keep-out planner's guarantee (no waypoint leg enters a keep-out polygon).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "shared/paths/path.hpp"
#include "shared/paths/path_builders.hpp"

namespace imp::paths {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Path, CircleIsSampledExactlyAtConstantSpeed) {
  Path path;
  ASSERT_EQ(build_circle({0.01, -0.02}, 0.025, 0.01, 0.0, false, 0.03, path), PathError::kOk);
  EXPECT_TRUE(path.loop);
  EXPECT_NEAR(path.duration_s, 2.0 * kPi * 0.025 / 0.01, 1e-12);
  PathCursor cursor;
  for (int i = 0; i <= 2000; ++i) {
    const double t = path.duration_s * 1.5 * i / 2000.0;  // one and a half laps
    const PathSample s = sample(path, t, cursor);
    EXPECT_NEAR((s.point - Vec2(0.01, -0.02)).norm(), 0.025, 1e-12) << t;
    EXPECT_NEAR(s.velocity.norm(), 0.01, 1e-12) << t;
    EXPECT_NEAR(s.offset_m, 0.03, 1e-15);
    EXPECT_FALSE(s.finished);
    // Counter-clockwise: the angle advances as speed/radius · t.
    const double angle = std::atan2(s.point.y() + 0.02, s.point.x() - 0.01);
    const double expected = std::remainder(0.01 / 0.025 * t, 2.0 * kPi);
    EXPECT_NEAR(std::remainder(angle - expected, 2.0 * kPi), 0.0, 1e-9) << t;
  }
}

TEST(Path, ClockwiseCircleTurnsTheOtherWay) {
  Path path;
  ASSERT_EQ(build_circle({0, 0}, 0.02, 0.01, 0.0, true, 0.0, path), PathError::kOk);
  PathCursor cursor;
  const PathSample s = sample(path, 0.1, cursor);
  EXPECT_LT(s.point.y(), 0.0);  // from (r, 0) clockwise goes to negative y first
}

TEST(Path, SamplingBackwardsAfterForwardGivesTheSameResult) {
  Path path;
  const double az[] = {0.0, kPi / 3, 2 * kPi / 3};
  ASSERT_EQ(build_combined({0, 0}, 0.025, az, 0.01, 0.03, path), PathError::kOk);
  PathCursor forward;
  std::vector<PathSample> samples;
  for (int i = 0; i < 500; ++i) samples.push_back(sample(path, i * 0.05, forward));
  for (int i = 499; i >= 0; --i) {
    PathCursor fresh;
    const PathSample expect = sample(path, i * 0.05, fresh);
    const PathSample got = sample(path, i * 0.05, forward);  // jumps backwards every time
    EXPECT_NEAR((got.point - expect.point).norm(), 0.0, 1e-15);
    EXPECT_NEAR((got.point - samples[static_cast<std::size_t>(i)].point).norm(), 0.0, 1e-15);
  }
}

TEST(Path, CombinedPathIsContinuousAndCrossesTheCentre) {
  Path path;
  const double az[] = {0.0, kPi / 4, kPi / 2, 3 * kPi / 4};
  ASSERT_EQ(build_combined({0, 0}, 0.025, az, 0.01, 0.03, path), PathError::kOk);
  for (std::uint32_t i = 0; i < path.segment_count; ++i) {
    const Segment& s = path.segments[i];
    const Segment& next = path.segments[(i + 1) % path.segment_count];
    EXPECT_NEAR((s.end() - next.start()).norm(), 0.0, 1e-12) << "segment " << i;
    EXPECT_GT(s.duration_s, 0.0);
  }
  // Every point is inside the circle; the centre is visited once per meridian.
  PathCursor cursor;
  int centre_visits = 0;
  bool near_centre = false;
  const double dt = 0.001;
  for (double t = 0.0; t < path.duration_s; t += dt) {
    const PathSample s = sample(path, t, cursor);
    EXPECT_LE(s.point.norm(), 0.025 + 1e-12);
    EXPECT_NEAR(s.velocity.norm(), 0.01, 1e-9);
    const bool near = s.point.norm() < 0.6 * 0.01 * dt;
    if (s.point.norm() < 0.01 * dt && !near_centre) ++centre_visits;
    near_centre = s.point.norm() < 0.01 * dt || (near_centre && near);
  }
  EXPECT_EQ(centre_visits, 4);
}

TEST(Path, NonLoopingPathFinishesAtItsEnd) {
  const Vec2 pts[] = {{0, 0}, {0.01, 0}, {0.01, 0.01}};
  const double speed[] = {0.005};
  Path path;
  ASSERT_EQ(build_polyline(pts, speed, 0.02, false, path), PathError::kOk);
  EXPECT_NEAR(path.duration_s, 4.0, 1e-12);
  PathCursor cursor;
  const PathSample mid = sample(path, 1.0, cursor);
  EXPECT_NEAR((mid.point - Vec2(0.005, 0)).norm(), 0.0, 1e-15);
  const PathSample end = sample(path, 10.0, cursor);
  EXPECT_TRUE(end.finished);
  EXPECT_NEAR((end.point - Vec2(0.01, 0.01)).norm(), 0.0, 1e-15);
  EXPECT_EQ(end.velocity.norm(), 0.0);
}

TEST(Path, TimedPolylineInterpolatesOffsetsAndRejectsBadTimes) {
  const Vec2 pts[] = {{0, 0}, {0.02, 0}, {0.02, 0.02}};
  const double times[] = {0.0, 1.0, 3.0};
  const double offsets[] = {0.03, 0.01, 0.01};
  Path path;
  ASSERT_EQ(build_timed_polyline(pts, times, offsets, path), PathError::kOk);
  PathCursor cursor;
  const PathSample s = sample(path, 0.5, cursor);
  EXPECT_NEAR(s.offset_m, 0.02, 1e-15);
  EXPECT_NEAR(s.offset_rate_m_per_s, -0.02, 1e-15);
  EXPECT_NEAR(s.point.x(), 0.01, 1e-15);
  const PathSample s2 = sample(path, 2.0, cursor);
  EXPECT_NEAR(s2.point.y(), 0.01, 1e-15);
  EXPECT_EQ(s2.offset_rate_m_per_s, 0.0);
  const double bad_times[] = {0.0, 1.0, 1.0};
  EXPECT_EQ(build_timed_polyline(pts, bad_times, offsets, path), PathError::kBadParameter);
  const double nan_offsets[] = {0.0, std::nan(""), 0.0};
  EXPECT_EQ(build_timed_polyline(pts, times, nan_offsets, path), PathError::kBadParameter);
}

TEST(Path, BuildersRejectBadParameters) {
  Path path;
  EXPECT_EQ(build_circle({0, 0}, -0.01, 0.01, 0, false, 0, path), PathError::kBadParameter);
  EXPECT_EQ(build_circle({0, 0}, 0.01, 0.0, 0, false, 0, path), PathError::kBadParameter);
  EXPECT_EQ(build_circle({0, std::nan("")}, 0.01, 0.01, 0, false, 0, path),
            PathError::kBadParameter);
  EXPECT_EQ(build_spiral({0, 0}, 0.0, 0.02, 0.0, 0.01, 0.0, path), PathError::kBadParameter);
  const Vec2 one[] = {{0, 0}};
  const double speed[] = {0.01};
  EXPECT_EQ(build_polyline(one, speed, 0.0, false, path), PathError::kBadParameter);
  // More points than segments fit.
  std::vector<Vec2> many(kMaxSegments + 2);
  for (std::size_t i = 0; i < many.size(); ++i) many[i] = Vec2(1e-3 * static_cast<double>(i), 0);
  EXPECT_EQ(build_polyline(many, speed, 0.0, false, path), PathError::kTooManySegments);
  const Vec2 concave[] = {{0, 0}, {0.02, 0}, {0.01, 0.005}, {0.02, 0.02}, {0, 0.02}};
  EXPECT_EQ(build_raster(concave, 0.002, 0.01, 0.0, path), PathError::kNonConvexRegion);
}

TEST(Path, RasterCoversTheSquareAndStaysInside) {
  const Vec2 square[] = {{-0.01, -0.01}, {0.01, -0.01}, {0.01, 0.01}, {-0.01, 0.01}};
  Path path;
  ASSERT_EQ(build_raster(square, 0.002, 0.01, 0.0, path), PathError::kOk);
  PathCursor cursor;
  double max_y = -1, min_y = 1;
  for (double t = 0.0; t <= path.duration_s; t += 0.01) {
    const PathSample s = sample(path, t, cursor);
    EXPECT_LE(std::abs(s.point.x()), 0.01 + 1e-12);
    EXPECT_LE(std::abs(s.point.y()), 0.01 + 1e-12);
    max_y = std::max(max_y, s.point.y());
    min_y = std::min(min_y, s.point.y());
  }
  EXPECT_GT(max_y - min_y, 0.02 - 0.002 - 1e-9);  // rows cover the square to within one spacing
}

TEST(Path, SpiralRadiusGrowsMonotonically) {
  Path path;
  ASSERT_EQ(build_spiral({0, 0}, 0.002, 0.02, 3.0, 0.01, 0.0, path), PathError::kOk);
  PathCursor cursor;
  double last = 0.0;
  for (double t = 0.0; t <= path.duration_s; t += path.duration_s / 300.0) {
    const double r = sample(path, t, cursor).point.norm();
    EXPECT_GE(r, last - 1e-6);  // chords cut inside the arc by at most r(1 − cos(π/256))
    last = r;
  }
  EXPECT_NEAR(last, 0.02, 1e-3);
}

TEST(OffsetProfile, RampsAndClamps) {
  const OffsetProfile p{.start_m = 0.0, .rate_m_per_s = -0.01, .delay_s = 2.0, .min_m = -0.06,
                        .max_m = 0.1};
  EXPECT_EQ(p.at(1.0), 0.0);
  EXPECT_NEAR(p.at(3.0), -0.01, 1e-15);
  EXPECT_NEAR(p.at(100.0), -0.06, 1e-15);
  // Its rate: zero before the delay, the ramp's while ramping, zero once clamped.
  EXPECT_EQ(p.rate_at(1.0), 0.0);
  EXPECT_EQ(p.rate_at(3.0), -0.01);
  EXPECT_EQ(p.rate_at(100.0), 0.0);
  for (double t = 2.5; t < 9.0; t += 0.37) {
    const double h = 1e-4;
    EXPECT_NEAR(p.rate_at(t), (p.at(t + h) - p.at(t - h)) / (2 * h), 1e-9) << "t = " << t;
  }
}

// Property test: for random keep-out layouts, every leg of the planned path stays outside every
// keep-out polygon, and the path starts and ends where asked.
TEST(KeepOut, PlannedLegsNeverEnterAKeepOut) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-0.03, 0.03);
  std::uniform_real_distribution<double> size(0.002, 0.008);
  int planned = 0;
  int unreachable = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Polygon> keepouts;
    const int n = 1 + trial % 4;
    for (int k = 0; k < n; ++k) {
      const Vec2 c(pos(rng), pos(rng));
      const double a = size(rng), b = size(rng);
      keepouts.push_back({c + Vec2(-a, -b), c + Vec2(a, -b), c + Vec2(a, b), c + Vec2(-a, b)});
    }
    const Vec2 start(-0.04, pos(rng)), goal(0.04, pos(rng));
    std::vector<Vec2> waypoints;
    const PathError e = plan_around_keepouts(start, goal, keepouts, 0.001, waypoints);
    if (e == PathError::kEndpointInKeepOut || e == PathError::kNoPath) {
      ++unreachable;
      continue;
    }
    ASSERT_EQ(e, PathError::kOk) << to_string(e);
    ++planned;
    ASSERT_GE(waypoints.size(), 2u);
    EXPECT_EQ(waypoints.front(), start);
    EXPECT_EQ(waypoints.back(), goal);
    double length = 0.0;
    for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
      length += (waypoints[i + 1] - waypoints[i]).norm();
      for (const Polygon& poly : keepouts) {
        // Dense sampling of the leg: no sample strictly inside.
        for (int j = 0; j <= 200; ++j) {
          const Vec2 p = waypoints[i] + (waypoints[i + 1] - waypoints[i]) * (j / 200.0);
          ASSERT_FALSE(inside_polygon(poly, p)) << "trial " << trial << " leg " << i;
        }
      }
    }
    EXPECT_GE(length, (goal - start).norm() - 1e-12);
  }
  EXPECT_GT(planned, 250);  // the layouts are sparse enough that most are plannable
  EXPECT_EQ(planned + unreachable, 300);
}

TEST(KeepOut, DirectPathWhenNothingIsInTheWay) {
  std::vector<Vec2> waypoints;
  const std::vector<Polygon> keepouts{{{0.0, 0.02}, {0.01, 0.02}, {0.01, 0.03}, {0.0, 0.03}}};
  ASSERT_EQ(plan_around_keepouts({-0.02, 0}, {0.02, 0}, keepouts, 0.001, waypoints),
            PathError::kOk);
  EXPECT_EQ(waypoints.size(), 2u);
}

TEST(KeepOut, StartInsideAKeepOutIsReported) {
  std::vector<Vec2> waypoints;
  const std::vector<Polygon> keepouts{{{-0.01, -0.01}, {0.01, -0.01}, {0.01, 0.01}, {-0.01, 0.01}}};
  EXPECT_EQ(plan_around_keepouts({0, 0}, {0.05, 0}, keepouts, 0.001, waypoints),
            PathError::kEndpointInKeepOut);
}

TEST(Geometry2d, SegmentIntersectionAndInsidePolygon) {
  EXPECT_TRUE(segments_intersect({0, 0}, {1, 1}, {0, 1}, {1, 0}));
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {0, 1}, {1, 1}));
  EXPECT_TRUE(segments_intersect({0, 0}, {1, 0}, {1, 0}, {2, 5}));  // shared end point
  const Vec2 tri[] = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_TRUE(inside_polygon(tri, {0.2, 0.2}));
  EXPECT_FALSE(inside_polygon(tri, {0.8, 0.8}));
}

}  // namespace
}  // namespace imp::paths
