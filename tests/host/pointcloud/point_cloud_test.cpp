#include "host/pointcloud/point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/host/segmentation/synthetic_scene.hpp"

namespace imp::host {
namespace {

constexpr int kW = 640;
constexpr int kH = 480;

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

RgbdFrame blank_frame(double depth_unit_m = 0.001) {
  RgbdFrame f;
  f.camera.intrinsics = {kW, kH, 600.0, 610.0, 321.25, 238.5};
  f.camera.depth_unit_m = depth_unit_m;
  f.depth.assign(static_cast<std::size_t>(kW * kH), 0);
  f.bgr.assign(static_cast<std::size_t>(3 * kW * kH), 0);
  f.capture_time_ns = 123456789;
  return f;
}

PointCloudConfig raw_config() {  // back-projection only: no voxels, no outliers, weights 1
  PointCloudConfig c;
  c.voxel_size_m = 0.0;
  c.outlier_neighbours = 0;
  c.contour_falloff_px = 0.0;
  return c;
}

std::size_t px(int u, int v) {
  return static_cast<std::size_t>(v * kW + u);
}

// The camera-frame point of pixel (u, v) at depth z, computed independently of the library.
Eigen::Vector3d pinhole(const PinholeIntrinsics& k, int u, int v, double z) {
  return {(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z};
}

TEST(PointCloud, BackProjectsATiltedPlaneExactly) {
  RgbdFrame f = blank_frame(1e-5);  // 10 µm counts: quantisation far below the tolerance
  Mask mask;
  mask.reshape(kW, kH);
  // Plane n·p = d in the camera frame, tilted 30° about the camera's x axis.
  const Eigen::Vector3d n = Eigen::Vector3d(0.0, std::sin(0.5236), -std::cos(0.5236));
  const double d = -0.4;  // z within 0.41–0.54 m (16-bit counts of 10 µm reach 0.655 m)
  const auto& k = f.camera.intrinsics;
  for (int v = 100; v < 380; ++v) {
    for (int u = 150; u < 500; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double z = d / n.dot(ray);
      f.depth[px(u, v)] = static_cast<std::uint16_t>(std::lround(z / 1e-5));
      mask.data[px(u, v)] = Mask::kObject;
    }
  }
  PointCloud cloud;
  const PointCloudStats st = build_point_cloud(f, mask, f.camera, raw_config(), cloud);
  ASSERT_EQ(cloud.size(), 280U * 350U);
  EXPECT_EQ(st.masked_pixels, 280U * 350U);
  EXPECT_EQ(st.back_projected, cloud.size());
  EXPECT_EQ(cloud.capture_time_ns, 123456789);
  double worst_pixel = 0.0;
  double worst_plane = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int u = static_cast<int>(cloud.pixels[i] % kW);
    const int v = static_cast<int>(cloud.pixels[i] / kW);
    const Eigen::Vector3d expect = pinhole(k, u, v, f.depth[cloud.pixels[i]] * 1e-5);
    worst_pixel = std::max(worst_pixel, (cloud.points[i].cast<double>() - expect).norm());
    worst_plane = std::max(worst_plane, std::abs(n.dot(cloud.points[i].cast<double>()) - d));
    EXPECT_EQ(cloud.weights[i], 1.0F);
  }
  EXPECT_LT(worst_pixel, 1e-7);  // float rounding of ~0.6 m coordinates
  EXPECT_LT(worst_plane, 1e-5);  // 10 µm depth quantisation
}

TEST(PointCloud, BackProjectsASphereOntoItsSurface) {
  RgbdFrame f = blank_frame(1e-5);
  Mask mask;
  mask.reshape(kW, kH);
  const Eigen::Vector3d c(0.03, -0.02, 0.55);
  const double r = 0.1;
  const auto& k = f.camera.intrinsics;
  std::size_t hits = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      // |t·ray − c|² = r²: nearest root.
      const double a = ray.squaredNorm();
      const double b = -2.0 * ray.dot(c);
      const double disc = b * b - 4.0 * a * (c.squaredNorm() - r * r);
      if (disc < 0.0) continue;
      const double t = (-b - std::sqrt(disc)) / (2.0 * a);
      f.depth[px(u, v)] = static_cast<std::uint16_t>(std::lround(t / 1e-5));
      mask.data[px(u, v)] = Mask::kObject;
      ++hits;
    }
  }
  PointCloud cloud;
  (void)build_point_cloud(f, mask, f.camera, raw_config(), cloud);
  ASSERT_EQ(cloud.size(), hits);
  double worst = 0.0;
  for (const auto& p : cloud.points) {
    worst = std::max(worst, std::abs((p.cast<double>() - c).norm() - r));
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(PointCloud, TransformsIntoTheBaseFrameWithTheExtrinsics) {
  RgbdFrame f = blank_frame();
  Mask mask;
  mask.reshape(kW, kH);
  for (int v = 200; v < 260; ++v) {
    for (int u = 300; u < 340; ++u) {
      f.depth[px(u, v)] = static_cast<std::uint16_t>(400 + u - v);
      mask.data[px(u, v)] = Mask::kObject;
    }
  }
  f.camera.T_base_camera = test::look_at({-0.3, -0.1, 0.6}, {0.26, 0.025, 0.13});
  PointCloud cloud;
  (void)build_point_cloud(f, mask, f.camera, raw_config(), cloud);
  ASSERT_EQ(cloud.size(), 60U * 40U);
  double worst = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int u = static_cast<int>(cloud.pixels[i] % kW);
    const int v = static_cast<int>(cloud.pixels[i] / kW);
    const Eigen::Vector3d p_base =
        f.camera.T_base_camera * pinhole(f.camera.intrinsics, u, v, (400 + u - v) * 0.001);
    worst = std::max(worst, (cloud.points[i].cast<double>() - p_base).norm());
  }
  EXPECT_LT(worst, 2e-7);
  // The explicit camera argument wins over the frame's own model.
  CameraModel identity = f.camera;
  identity.T_base_camera = Eigen::Isometry3d::Identity();
  PointCloud in_camera;
  (void)build_point_cloud(f, mask, identity, raw_config(), in_camera);
  ASSERT_EQ(in_camera.size(), cloud.size());
  EXPECT_NEAR(in_camera.points[0].z(), f.depth[in_camera.pixels[0]] * 0.001, 1e-7);
}

// Small 5×5-pixel patches, each back-projecting into the middle of its own 2 cm voxel (two of
// them share one): the count, the centroids, the representative pixels and the weights are
// known exactly.
TEST(PointCloud, VoxelFilterKeepsOnePointPerOccupiedVoxel) {
  RgbdFrame f = blank_frame();
  f.camera.intrinsics = {kW, kH, 600.0, 600.0, 320.0, 240.0};
  Mask mask;
  mask.reshape(kW, kH);
  const double z = 0.51;  // the middle of the voxel layer [0.50, 0.52)
  // Pixel centres of voxel centres ((i + 0.5)·2 cm) at z: u = cx + x·f/z.
  struct Patch {
    int u, v;
  };
  std::vector<Patch> patches;
  for (int i = -4; i < 4; ++i) {
    for (int j = -3; j < 3; ++j) {
      patches.push_back({static_cast<int>(std::lround(320.0 + (i + 0.5) * 0.02 * 600.0 / z)),
                         static_cast<int>(std::lround(240.0 + (j + 0.5) * 0.02 * 600.0 / z))});
    }
  }
  for (const Patch& p : patches) {
    for (int dv = -2; dv <= 2; ++dv) {
      for (int du = -2; du <= 2; ++du) {
        f.depth[px(p.u + du, p.v + dv)] = 510;
        mask.data[px(p.u + du, p.v + dv)] = Mask::kObject;
      }
    }
  }
  // A second, 3-pixel-wide patch in the first patch's voxel, 6 px to its right (3 mm at 0.51 m;
  // the voxel's half-width there is 17 px).
  const Patch extra{patches[0].u + 8, patches[0].v};
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      f.depth[px(extra.u + du, extra.v + dv)] = 510;
      mask.data[px(extra.u + du, extra.v + dv)] = Mask::kObject;
    }
  }
  PointCloudConfig c = raw_config();
  c.voxel_size_m = 0.02;
  PointCloud cloud;
  const PointCloudStats st = build_point_cloud(f, mask, f.camera, c, cloud);
  EXPECT_EQ(st.back_projected, patches.size() * 25 + 9);
  ASSERT_EQ(cloud.size(), patches.size());
  EXPECT_EQ(st.after_voxel, patches.size());
  const Eigen::Vector3d extra_centre = pinhole(f.camera.intrinsics, extra.u, extra.v, z);
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const Patch& p = patches[k];
    const Eigen::Vector3d centre = pinhole(f.camera.intrinsics, p.u, p.v, z);
    // The shared voxel's centroid lies between its two patches, weighted by their pixel counts.
    const Eigen::Vector3d expect = k == 0 ? (25.0 * centre + 9.0 * extra_centre) / 34.0 : centre;
    std::size_t best = 0;
    for (std::size_t i = 1; i < cloud.size(); ++i) {
      if ((cloud.points[i].cast<double>() - expect).norm() <
          (cloud.points[best].cast<double>() - expect).norm()) {
        best = i;
      }
    }
    EXPECT_LT((cloud.points[best].cast<double>() - expect).norm(), 1e-6) << "patch " << k;
    EXPECT_EQ(cloud.weights[best], 1.0F);
    // The representative pixel is the member nearest the centroid: the patch centre, or for the
    // shared voxel two pixels towards the small patch (the centroid moved 9/34 × 8 = 2.1 px).
    const int du = k == 0 ? 2 : 0;
    EXPECT_EQ(cloud.pixels[best], static_cast<std::uint32_t>(px(p.u + du, p.v))) << "patch " << k;
  }
}

TEST(PointCloud, StatisticalOutlierRemovalDropsFlyingPixels) {
  RgbdFrame f = blank_frame();
  Mask mask;
  mask.reshape(kW, kH);
  for (int v = 140; v < 340; ++v) {
    for (int u = 220; u < 420; ++u) {
      f.depth[px(u, v)] = 500;
      mask.data[px(u, v)] = Mask::kObject;
    }
  }
  // 30 flying pixels scattered 5–35 cm behind the plane (mixed pixels at a depth edge).
  std::vector<std::size_t> flying;
  for (int i = 0; i < 30; ++i) {
    const std::size_t p = px(230 + 6 * i, 150 + 5 * i);
    f.depth[p] = static_cast<std::uint16_t>(550 + 10 * i);
    flying.push_back(p);
  }
  PointCloudConfig c;
  c.voxel_size_m = 0.003;
  c.outlier_neighbours = 12;
  c.outlier_stddev_mul = 2.0;
  c.contour_falloff_px = 0.0;
  PointCloud cloud;
  const PointCloudStats st = build_point_cloud(f, mask, f.camera, c, cloud);
  EXPECT_GE(st.outliers_removed, 30U);
  EXPECT_LT(st.outliers_removed, st.after_voxel / 50);  // the plane stays (≥ 98 % of it)
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_LT(cloud.points[i].z(), 0.51F) << "pixel " << cloud.pixels[i];
  }
  // Without the removal they are there.
  c.outlier_neighbours = 0;
  PointCloud all;
  (void)build_point_cloud(f, mask, f.camera, c, all);
  const auto far = std::count_if(all.points.begin(), all.points.end(),
                                 [](const Eigen::Vector3f& p) { return p.z() > 0.54F; });
  EXPECT_EQ(far, 30);
}

// The object: the 200 x 200 pixel square [100, 300)², flat at 0.6 m, everything else empty.
void square_at_60cm(RgbdFrame& f, Mask& mask) {
  mask.reshape(kW, kH);
  for (int v = 100; v < 300; ++v) {
    for (int u = 100; u < 300; ++u) {
      f.depth[px(u, v)] = 600;
      mask.data[px(u, v)] = Mask::kObject;
    }
  }
}

TEST(PointCloud, WeightsFallOffTowardsTheMaskContour) {
  RgbdFrame f = blank_frame();
  Mask mask;
  square_at_60cm(f, mask);
  PointCloudConfig c = raw_config();
  c.contour_falloff_px = 6.0;
  PointCloud cloud;
  (void)build_point_cloud(f, mask, f.camera, c, cloud);
  ASSERT_EQ(cloud.size(), 200U * 200U);
  std::size_t below_one = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int u = static_cast<int>(cloud.pixels[i] % kW);
    const int v = static_cast<int>(cloud.pixels[i] / kW);
    // Distance to the nearest background pixel (a square: the nearest side), exact L2.
    const int d = std::min({u - 99, 300 - u, v - 99, 300 - v});
    const float expect = std::min(1.0F, static_cast<float>(d) / 6.0F);
    ASSERT_NEAR(cloud.weights[i], expect, 1e-4F) << "pixel " << u << "," << v;
    below_one += cloud.weights[i] < 1.0F;
  }
  EXPECT_EQ(below_one, 200U * 200U - 190U * 190U);  // a 5-pixel ring
  // min_weight drops the outermost ring (weight 1/6) before anything else.
  c.min_weight = 0.2;
  PointCloud trimmed;
  (void)build_point_cloud(f, mask, f.camera, c, trimmed);
  EXPECT_EQ(trimmed.size(), 198U * 198U);
}

// A plane at 0.6 m: with the tool position given, the points within tool_clearance_m of it go,
// every other stays; without a position (or with a non-finite one, or clearance 0) all stay.
TEST(PointCloud, DropsThePointsNearTheToolWhenItsPositionIsKnown) {
  RgbdFrame f = blank_frame();
  Mask mask;
  square_at_60cm(f, mask);
  PointCloudConfig c = raw_config();
  c.tool_clearance_m = 0.02;
  PointCloudBuilder builder(c);
  PointCloud cloud;
  EXPECT_EQ(builder.build(f, mask, cloud).near_tool, 0U);
  EXPECT_EQ(cloud.size(), 200U * 200U);
  // The tool 1 cm in front of the plane's pixel (200, 200): the plane within sqrt(2² − 1²) cm.
  const Eigen::Vector3d on_plane = pinhole(f.camera.intrinsics, 200, 200, 0.6);
  f.tool_position_m = on_plane - Eigen::Vector3d(0, 0, 0.01);
  const PointCloudStats st = builder.build(f, mask, cloud);
  EXPECT_TRUE(st.tool_cleared);
  std::size_t expect_near = 0;
  for (int v = 100; v < 300; ++v) {
    for (int u = 100; u < 300; ++u) {
      expect_near += (pinhole(f.camera.intrinsics, u, v, 0.6) - *f.tool_position_m).norm() < 0.02;
    }
  }
  EXPECT_GT(expect_near, 900U);  // a disc of 1.73 cm radius at 1 mm per pixel: ~940 px
  EXPECT_EQ(st.near_tool, expect_near);
  EXPECT_EQ(cloud.size(), 200U * 200U - expect_near);
  for (const Eigen::Vector3f& p : cloud.points) {
    ASSERT_GE((p.cast<double>() - *f.tool_position_m).norm(), 0.02 - 1e-6);
  }
  f.tool_position_m = Eigen::Vector3d(std::nan(""), 0.0, 0.0);
  const PointCloudStats nan_tool = builder.build(f, mask, cloud);
  EXPECT_FALSE(nan_tool.tool_cleared);
  EXPECT_EQ(nan_tool.near_tool, 0U);
  EXPECT_EQ(cloud.size(), 200U * 200U);
  f.tool_position_m = on_plane;
  PointCloudBuilder off(raw_config());
  EXPECT_EQ(off.build(f, mask, cloud).near_tool, 0U);
  EXPECT_EQ(cloud.size(), 200U * 200U);
}

TEST(PointCloud, IgnoresHolesAndDepthOutsideTheRange) {
  RgbdFrame f = blank_frame();
  Mask mask;
  mask.reshape(kW, kH);
  for (int u = 0; u < 40; ++u) {
    mask.data[px(u, 10)] = Mask::kObject;
    f.depth[px(u, 10)] =
        static_cast<std::uint16_t>(u < 10 ? 0 : (u < 20 ? 50 : (u < 30 ? 800 : 5000)));
  }
  PointCloud cloud;
  const PointCloudStats st = build_point_cloud(f, mask, f.camera, raw_config(), cloud);
  EXPECT_EQ(st.masked_pixels, 40U);
  EXPECT_EQ(cloud.size(), 10U);  // 0: hole; 5 cm and 5 m: outside [0.1, 3] m
  // An empty mask gives an empty cloud.
  Mask none;
  none.reshape(kW, kH);
  EXPECT_EQ(build_point_cloud(f, none, f.camera, PointCloudConfig{}, cloud).back_projected, 0U);
  EXPECT_EQ(cloud.size(), 0U);
}

TEST(PointCloud, RejectsMasksAndFramesOfTheWrongSize) {
  RgbdFrame f = blank_frame();
  Mask small;
  small.reshape(320, 240);
  PointCloud cloud;
  const std::string m1 =
      thrown_message([&] { (void)build_point_cloud(f, small, f.camera, {}, cloud); });
  EXPECT_NE(m1.find("320x240"), std::string::npos) << m1;
  EXPECT_NE(m1.find("640x480"), std::string::npos) << m1;
  Mask mask;
  mask.reshape(kW, kH);
  f.depth.resize(100);
  const std::string m2 =
      thrown_message([&] { (void)build_point_cloud(f, mask, f.camera, {}, cloud); });
  EXPECT_NE(m2.find("100 depth samples"), std::string::npos) << m2;
}

TEST(PointCloudConfig, InconsistentValuesNameTheField) {
  PointCloudConfig c;
  c.voxel_size_m = -1.0;
  EXPECT_NE(thrown_message([&] { PointCloudBuilder b(c); }).find("voxel_size_m"),
            std::string::npos);
  c = PointCloudConfig{};
  c.max_depth_m = 0.05;
  EXPECT_NE(thrown_message([&] { PointCloudBuilder b(c); }).find("max_depth_m"), std::string::npos);
  PointCloudConfig d;
  config::load_string("voxel_size_m = 0.005\noutlier_neighbours = 8\n", "cloud.toml",
                      [&](config::Section& s) { bind(s, d); });
  EXPECT_DOUBLE_EQ(d.voxel_size_m, 0.005);
  EXPECT_EQ(d.outlier_neighbours, 8);
  const std::string bad = thrown_message([&] {
    config::load_string("min_depth_m = 2.0\nmax_depth_m = 1.0\n", "cloud.toml",
                        [&](config::Section& s) { bind(s, d); });
  });
  EXPECT_NE(bad.find("cloud.toml"), std::string::npos) << bad;
  EXPECT_NE(bad.find("max_depth_m"), std::string::npos) << bad;
}

// The whole stage on a noisy ray-cast balloon: points in the base frame lie on the sphere to
// within the depth noise, and every point's pixel is an object pixel.
TEST(PointCloud, BalloonCloudLiesOnTheTrueSphereInTheBaseFrame) {
  test::SyntheticScene sc;
  const test::SyntheticFrame f = test::render(sc);
  PointCloudBuilder builder{PointCloudConfig{}};
  PointCloud cloud;
  const PointCloudStats st = builder.build(f.frame, f.object, cloud);
  ASSERT_GT(cloud.size(), 1000U);
  std::vector<double> err;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    ASSERT_TRUE(f.object.data[cloud.pixels[i]] != 0);
    err.push_back(std::abs((cloud.points[i].cast<double>() - sc.balloon_centre_base_m).norm() -
                           sc.balloon_radius_m));
  }
  std::sort(err.begin(), err.end());
  const double p50 = err[err.size() / 2];
  const double p95 = err[err.size() * 95 / 100];
  std::printf(
      "balloon cloud: %zu px -> %zu points -> %zu voxels, %zu outliers; |r - R| median "
      "%.2f mm, p95 %.2f mm\n",
      st.masked_pixels, st.back_projected, st.after_voxel, st.outliers_removed, 1e3 * p50,
      1e3 * p95);
  EXPECT_LT(p50, 0.0008);
  EXPECT_LT(p95, 0.0025);
  // The same builder again reuses its buffers and gives the same cloud.
  PointCloud again;
  (void)builder.build(f.frame, f.object, again);
  EXPECT_EQ(again.points, cloud.points);
}

TEST(PointCloud, GridAndKdTreeOutlierSearchesKeepTheSamePoints) {
  // The balloon with the arm in front (depth edges, the arm's shadow): every point has its k
  // nearest neighbours within the grid's reach, so the grid search's statistic is the k-d
  // tree's and both keep the same points. (With isolated points the grid counts their missing
  // neighbours at its reach, a lower bound: the cloud's mean and spread, and so a borderline
  // point or two, may then differ.)
  test::SyntheticScene sc;
  sc.robot = test::default_arm(sc, 0.03, -0.3);
  const test::SyntheticFrame f = test::render(sc);
  PointCloudConfig grid;
  PointCloudConfig kdtree;
  kdtree.outlier_search = PointCloudConfig::OutlierSearch::kKdTree;
  PointCloud a;
  PointCloud b;
  const PointCloudStats sa = PointCloudBuilder(grid).build(f.frame, f.object, a);
  const PointCloudStats sb = PointCloudBuilder(kdtree).build(f.frame, f.object, b);
  std::printf("outliers: grid %zu, k-d tree %zu of %zu voxels\n", sa.outliers_removed,
              sb.outliers_removed, sa.after_voxel);
  EXPECT_GT(sa.outliers_removed, 0U);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.points, b.points);
}

}  // namespace
}  // namespace imp::host
