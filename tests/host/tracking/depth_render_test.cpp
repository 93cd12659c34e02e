#include "host/tracking/depth_render.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace imp::host::tracking {
namespace {

CameraModel test_camera() {
  CameraModel c;
  c.intrinsics = {.width = 64, .height = 48, .fx = 60.0, .fy = 60.0, .cx = 31.5, .cy = 23.5};
  return c;  // camera frame = base frame
}

TEST(DepthRender, ReducedCameraKeepsTheRaysOfThePixelBlocks) {
  ReducedCamera r;
  ASSERT_TRUE(make_reduced_camera(test_camera(), 4, r));
  EXPECT_EQ(r.width, 16);
  EXPECT_EQ(r.height, 12);
  // The centre of full pixels 0..3 (1.5) maps to the centre of reduced pixel 0.
  EXPECT_DOUBLE_EQ((60.0 * ((1.5 - 31.5) / 60.0)) / 4.0 + r.cx, 0.0);
  CameraModel bad = test_camera();
  bad.intrinsics.fy = -1.0;
  EXPECT_FALSE(make_reduced_camera(bad, 4, r));
  bad = test_camera();
  bad.T_base_camera.translation().z() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(make_reduced_camera(bad, 4, r));
  EXPECT_FALSE(make_reduced_camera(test_camera(), 0, r));
}

TEST(DepthRender, TiltedPlaneDepthIsExactAtPixelCentres) {
  ReducedCamera cam;
  ASSERT_TRUE(make_reduced_camera(test_camera(), 2, cam));
  // Plane z = 0.5 + 0.2 x, a big quad covering the view.
  const auto z_of = [](double x, double y) {
    (void)y;
    return 0.5 + 0.2 * x;
  };
  std::vector<Eigen::Vector3d> nodes;
  for (double y : {-1.0, 1.0}) {
    for (double x : {-1.0, 1.0}) {
      // Points on the plane: solve for the point at (x, y) in camera-normalised coordinates.
      const double z = 0.5 / (1.0 - 0.2 * x * 0.5);
      nodes.emplace_back(x * 0.5 * z, y * 0.5 * z, z);
    }
  }
  // Re-project the corners exactly onto the plane z = 0.5 + 0.2 x.
  for (auto& p : nodes)
    p.z() = z_of(p.x(), p.y());
  const std::vector<std::array<int, 3>> tris{{0, 1, 3}, {0, 3, 2}};
  std::vector<float> zbuf(cam.pixel_count());
  render_depth(cam, nodes, tris, 0.01, zbuf);
  int covered = 0;
  double worst = 0.0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const float z = zbuf[static_cast<std::size_t>(v * cam.width + u)];
      if (!std::isfinite(z)) continue;
      ++covered;
      // Ray through the pixel centre meets the plane at z = 0.5 / (1 − 0.2·a), a = (u − cx)/fx.
      const double a = (u - cam.cx) / cam.fx;
      worst = std::max(worst, std::abs(z - 0.5 / (1.0 - 0.2 * a)));
    }
  }
  EXPECT_GT(covered, static_cast<int>(cam.pixel_count() / 2));
  EXPECT_LT(worst, 1e-6);
}

TEST(DepthRender, NearerTriangleWinsAndTrianglesBehindTheCameraAreSkipped) {
  ReducedCamera cam;
  ASSERT_TRUE(make_reduced_camera(test_camera(), 1, cam));
  const std::vector<Eigen::Vector3d> nodes{{-1, -1, 2},     {1, -1, 2},     {0, 1, 2},    // far
                                           {-0.1, -0.1, 1}, {0.1, -0.1, 1}, {0, 0.1, 1},  // near
                                           {-1, -1, -1},    {1, -1, -1},    {0, 1, -1}};  // behind
  const std::vector<std::array<int, 3>> tris{{0, 1, 2}, {3, 4, 5}, {6, 7, 8}};
  std::vector<float> zbuf(cam.pixel_count());
  render_depth(cam, nodes, tris, 0.01, zbuf);
  const auto at = [&](int u, int v) { return zbuf[static_cast<std::size_t>(v * cam.width + u)]; };
  EXPECT_FLOAT_EQ(at(32, 23), 1.0f);  // centre: the near triangle
  EXPECT_FLOAT_EQ(at(32, 40), 2.0f);  // below it: only the far one
  EXPECT_FALSE(std::isfinite(at(0, 0)));
}

TEST(DepthRender, ObservedDepthReducesToTheNearestValidSample) {
  ReducedCamera cam;
  ASSERT_TRUE(make_reduced_camera(test_camera(), 4, cam));
  std::vector<std::uint16_t> depth(64 * 48, 0);
  depth[0] = 900;
  depth[1] = 700;
  depth[64 * 3 + 3] = 800;   // same 4×4 block
  depth[64 * 4 + 4] = 1200;  // block (1, 1)
  std::vector<float> reduced(cam.pixel_count());
  reduce_observed_depth(cam, 64, 48, depth, 0.001, reduced);
  EXPECT_FLOAT_EQ(reduced[0], 0.7f);
  EXPECT_FLOAT_EQ(reduced[static_cast<std::size_t>(cam.width + 1)], 1.2f);
  EXPECT_FALSE(std::isfinite(reduced[2]));  // no valid sample
}

}  // namespace
}  // namespace imp::host::tracking
