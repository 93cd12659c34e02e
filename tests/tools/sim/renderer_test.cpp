// The RGB-D renderer against analytic geometry: exact depth with noise off, the depth noise
// σ(z) = a·z² measured over a frame set, holes at grazing angles and random dropouts, the
// robot's occlusion removing exactly the expected object pixels, determinism by seed, colour.
#include "tools/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace imp::sim {
namespace {

struct StillScene {
  Scenario sc;
  StillScene() {
    sc.object.motion = ObjectMotion::kStill;
    sc.object.still_radius_m = 0.10;
  }
  [[nodiscard]] SceneState scene() const {
    SceneState s;
    s.radius_m = sc.object.still_radius_m;
    return s;
  }
};

NoiseConfig noise_off() {
  NoiseConfig n;
  n.enabled = false;
  return n;
}

// Independent analytic intersection in the camera's optical frame: the z-depth of the first
// point where pixel (u, v)'s ray meets the sphere above the base plane, or −1.
double analytic_depth(const CameraConfig& cam, const Eigen::Vector3d& c_base, double R, int u,
                      int v, Eigen::Vector3d* normal = nullptr) {
  const Eigen::Isometry3d T = cam.T_base_camera();
  const Eigen::Vector3d c = T.inverse() * c_base;  // centre in the camera frame
  const Eigen::Vector3d up = T.linear().transpose() * Eigen::Vector3d::UnitZ();
  const auto& k = cam.intrinsics;
  const Eigen::Vector3d dir = Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0).normalized();
  const double proj = dir.dot(c);
  const double miss2 = c.squaredNorm() - proj * proj;
  if (miss2 > R * R) return -1.0;
  const double s = proj - std::sqrt(R * R - miss2);  // distance along the unit ray
  if (s <= 0.0) return -1.0;
  const Eigen::Vector3d p = s * dir;
  if ((p - c).dot(up) < 0.0) return -1.0;  // below the base plane: the platform hides it
  if (normal) *normal = T.linear() * (p - c) / R;
  return p.z();
}

TEST(Renderer, NoiseOffDepthOfTheBalloonIsTheAnalyticSphere) {
  StillScene s;
  s.sc.camera.noise = noise_off();
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth truth;
  r.render(s.scene(), 7, frame, truth);
  EXPECT_EQ(frame.sequence, 7u);
  EXPECT_EQ(truth.sequence, 7u);
  const int w = s.sc.camera.intrinsics.width;
  const int h = s.sc.camera.intrinsics.height;
  const Eigen::Vector3d c(s.sc.object.center_base_m[0], s.sc.object.center_base_m[1],
                          s.sc.object.center_base_m[2]);
  std::size_t object = 0;
  std::size_t mismatched_labels = 0;
  double worst_truth_rel = 0.0;
  double worst_counts_m = 0.0;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v * w + u);
      const double z = analytic_depth(s.sc.camera, c, 0.10, u, v);
      const bool expected_object = z > 0.0;
      if (expected_object != truth.is_object(i)) {
        ++mismatched_labels;
        continue;
      }
      if (!expected_object) continue;
      ++object;
      worst_truth_rel = std::max(worst_truth_rel, std::abs(truth.depth_m[i] - z) / z);
      worst_counts_m =
          std::max(worst_counts_m, std::abs(frame.depth[i] * s.sc.camera.depth_unit_m - z));
    }
  }
  EXPECT_GT(object, 5000u);
  EXPECT_EQ(truth.object_pixels, object + mismatched_labels * 0);  // every label matched
  EXPECT_EQ(mismatched_labels, 0u);
  // Exact depth to float precision; the delivered counts exact to the quantisation.
  EXPECT_LE(worst_truth_rel, 2.0 * std::numeric_limits<float>::epsilon());
  EXPECT_LE(worst_counts_m, 0.5 * s.sc.camera.depth_unit_m + 1e-9);
}

TEST(Renderer, DepthNoiseStatisticsMatchTheModelWithinFivePercent) {
  StillScene s;
  NoiseConfig& n = s.sc.camera.noise;
  n.enabled = true;
  n.max_incidence_deg = 90.0;  // no holes: every pixel carries a noise sample
  n.dropout_probability = 0.0;
  s.sc.camera.depth_unit_m = 1e-4;  // quantisation far below σ
  s.sc.camera.max_depth_m = 6.0;
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth truth;
  const double a = n.depth_sigma_coeff_per_m;
  const double q2 = s.sc.camera.depth_unit_m * s.sc.camera.depth_unit_m / 12.0;
  // Normalised residuals e / σ(z) per depth band: their variance must be 1 (quantisation
  // variance removed, Sheppard), their mean 0.
  struct Band {
    double lo, hi, sum = 0.0, sum2 = 0.0, n = 0.0;
  };
  std::vector<Band> bands{{0.3, 0.7}, {0.7, 1.1}, {1.1, 1.6}, {1.6, 2.5}};
  for (int f = 0; f < 4; ++f) {
    r.render(s.scene(), static_cast<std::uint64_t>(f), frame, truth);
    for (std::size_t i = 0; i < frame.depth.size(); ++i) {
      const double z = truth.depth_m[i];
      if (frame.depth[i] == 0 || z <= 0.0) continue;
      const double e = frame.depth[i] * s.sc.camera.depth_unit_m - z;
      const double sigma2 = a * a * z * z * z * z;
      for (Band& b : bands) {
        if (z >= b.lo && z < b.hi) {
          b.sum += e / std::sqrt(sigma2 + q2);
          b.sum2 += e * e / (sigma2 + q2);
          b.n += 1.0;
        }
      }
    }
  }
  for (const Band& b : bands) {
    EXPECT_GT(b.n, 5000.0) << "band " << b.lo << ".." << b.hi;
    if (b.n < 100.0) continue;
    const double mean = b.sum / b.n;
    const double var = b.sum2 / b.n - mean * mean;
    EXPECT_NEAR(std::sqrt(var), 1.0, 0.05) << "band " << b.lo << ".." << b.hi;
    EXPECT_NEAR(mean, 0.0, 0.02) << "band " << b.lo << ".." << b.hi;
  }
}

TEST(Renderer, HolesAtGrazingAnglesOnly) {
  StillScene s;
  NoiseConfig& n = s.sc.camera.noise;
  n.enabled = true;
  n.depth_sigma_coeff_per_m = 0.0;
  n.dropout_probability = 0.0;
  n.max_incidence_deg = 70.0;
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth truth;
  r.render(s.scene(), 0, frame, truth);
  const int w = s.sc.camera.intrinsics.width;
  const Eigen::Vector3d c(s.sc.object.center_base_m[0], s.sc.object.center_base_m[1],
                          s.sc.object.center_base_m[2]);
  const Eigen::Vector3d o = s.sc.camera.T_base_camera().translation();
  std::size_t grazing = 0, grazing_holes = 0, facing = 0, facing_holes = 0;
  for (std::size_t i = 0; i < frame.depth.size(); ++i) {
    if (!truth.is_object(i)) continue;
    const int u = static_cast<int>(i) % w;
    const int v = static_cast<int>(i) / w;
    Eigen::Vector3d normal;
    const double z = analytic_depth(s.sc.camera, c, 0.10, u, v, &normal);
    ASSERT_GT(z, 0.0);
    const Eigen::Vector3d ray = r.pixel_ray_base(u, v).normalized();
    const double incidence = std::acos(std::clamp(-normal.dot(ray), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    (void)o;
    if (incidence > 70.5) {
      ++grazing;
      grazing_holes += frame.depth[i] == 0;
    } else if (incidence < 69.5) {
      ++facing;
      facing_holes += frame.depth[i] == 0;
    }
  }
  EXPECT_GT(grazing, 100u);
  EXPECT_EQ(grazing_holes, grazing);  // every grazing pixel is a hole
  EXPECT_GT(facing, 1000u);
  EXPECT_EQ(facing_holes, 0u);  // no other hole
}

TEST(Renderer, RandomDropoutsAtTheConfiguredRate) {
  StillScene s;
  NoiseConfig& n = s.sc.camera.noise;
  n.enabled = true;
  n.depth_sigma_coeff_per_m = 0.0;
  n.max_incidence_deg = 90.0;
  n.dropout_probability = 0.05;
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth truth;
  r.render(s.scene(), 0, frame, truth);
  double in_range = 0.0, holes = 0.0;
  for (std::size_t i = 0; i < frame.depth.size(); ++i) {
    const double z = truth.depth_m[i];
    if (z < s.sc.camera.min_depth_m || z > s.sc.camera.max_depth_m) continue;
    in_range += 1.0;
    holes += frame.depth[i] == 0;
  }
  const double p = holes / in_range;
  const double sd = std::sqrt(0.05 * 0.95 / in_range);
  EXPECT_NEAR(p, 0.05, 4.0 * sd) << p;
}

// The pixels whose ray meets a sphere (analytically).
std::vector<bool> sphere_pixels(const Renderer& r, const CameraConfig& cam, const SphereShape& s) {
  const int w = cam.intrinsics.width;
  const int h = cam.intrinsics.height;
  const Eigen::Vector3d o = cam.T_base_camera().translation();
  std::vector<bool> hit(static_cast<std::size_t>(w * h), false);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d = r.pixel_ray_base(u, v).normalized();
      const Eigen::Vector3d oc = s.center_base_m - o;
      const double proj = d.dot(oc);
      hit[static_cast<std::size_t>(v * w + u)] =
          proj > 0.0 && oc.squaredNorm() - proj * proj <= s.radius_m * s.radius_m;
    }
  }
  return hit;
}

TEST(Renderer, RobotLinkInFrontRemovesExactlyTheExpectedObjectPixels) {
  StillScene s;
  s.sc.camera.noise = noise_off();
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth clear, occluded;
  SceneState scene = s.scene();
  r.render(scene, 0, frame, clear);
  const double patch_clear = clear.patch_visible_fraction;

  // A 2.5 cm sphere halfway between the camera and the pole, slightly off the line of sight.
  const Eigen::Vector3d o = s.sc.camera.T_base_camera().translation();
  const Eigen::Vector3d pole(0.26, 0.025, 0.18);
  SphereShape link{0.5 * (o + pole) + Eigen::Vector3d(0.0, 0.01, 0.0), 0.025};
  scene.robot.spheres.push_back(link);
  r.render(scene, 1, frame, occluded);
  const std::vector<bool> in_link = sphere_pixels(r, s.sc.camera, link);

  std::size_t link_pixels = 0, removed = 0, unexpected = 0, wrong_robot = 0, appeared = 0;
  for (std::size_t i = 0; i < in_link.size(); ++i) {
    link_pixels += in_link[i];
    const bool robot = occluded.label[i] == static_cast<std::uint8_t>(PixelLabel::kRobot);
    wrong_robot += robot != in_link[i];
    if (clear.is_object(i) && !occluded.is_object(i)) {
      ++removed;
      unexpected += !in_link[i];
    }
    appeared += !clear.is_object(i) && occluded.is_object(i);
  }
  EXPECT_EQ(wrong_robot, 0u) << "robot labels where the sphere is not, or not where it is";
  EXPECT_EQ(appeared, 0u);
  EXPECT_GT(removed, 500u);
  EXPECT_EQ(unexpected, 0u);
  EXPECT_EQ(occluded.robot_pixels, link_pixels);
  EXPECT_EQ(clear.object_pixels - occluded.object_pixels, removed);
  // The link hides part of the patch around the pole.
  EXPECT_LT(occluded.patch_visible_fraction, patch_clear);
  EXPECT_GT(patch_clear, 0.3);
}

TEST(Renderer, CylinderLinkOccludesLikeItsAnalyticSilhouette) {
  StillScene s;
  s.sc.camera.noise = noise_off();
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth clear, occluded;
  SceneState scene = s.scene();
  r.render(scene, 0, frame, clear);
  // A vertical cylinder standing just in front of the balloon, towards the camera.
  CylinderShape cyl;
  cyl.T_base_geom.translation() = Eigen::Vector3d(0.12, -0.02, 0.20);
  cyl.radius_m = 0.015;
  cyl.half_length_m = 0.08;
  scene.robot.cylinders.push_back(cyl);
  r.render(scene, 1, frame, occluded);
  const int w = s.sc.camera.intrinsics.width;
  const Eigen::Vector3d o = s.sc.camera.T_base_camera().translation();
  std::size_t removed = 0, wrong = 0;
  for (std::size_t i = 0; i < clear.label.size(); ++i) {
    const Eigen::Vector3d d = r.pixel_ray_base(static_cast<int>(i) % w, static_cast<int>(i) / w);
    // Ray–infinite vertical cylinder, then the height check at the entry point.
    const Eigen::Vector2d oc = o.head<2>() - cyl.T_base_geom.translation().head<2>();
    const Eigen::Vector2d d2 = d.head<2>();
    const double A = d2.squaredNorm(), B = d2.dot(oc), C = oc.squaredNorm() - cyl.radius_m * cyl.radius_m;
    bool hits = false;
    if (B * B - A * C >= 0.0) {
      const double t = (-B - std::sqrt(B * B - A * C)) / A;
      const double z = o.z() + t * d.z() - cyl.T_base_geom.translation().z();
      hits = t > 0.0 && std::abs(z) <= cyl.half_length_m;
      if (!hits && t > 0.0) {  // through the top cap
        const double tc = (cyl.T_base_geom.translation().z() + cyl.half_length_m - o.z()) / d.z();
        const Eigen::Vector2d pc = oc + tc * d2;
        hits = tc > 0.0 && pc.squaredNorm() <= cyl.radius_m * cyl.radius_m;
      }
    }
    if (clear.is_object(i) && !occluded.is_object(i)) {
      ++removed;
      wrong += !hits;
    }
    if (clear.is_object(i) && hits) wrong += occluded.is_object(i);
  }
  EXPECT_GT(removed, 200u);
  EXPECT_EQ(wrong, 0u);
}

TEST(Renderer, SameSeedSameFramesOtherSeedOtherNoise) {
  StillScene s;
  Renderer a(s.sc.camera, s.sc.object, s.sc.scene);
  Renderer b(s.sc.camera, s.sc.object, s.sc.scene);
  CameraConfig other = s.sc.camera;
  other.seed = s.sc.camera.seed + 1;
  Renderer c(other, s.sc.object, s.sc.scene);
  host::RgbdFrame fa, fb, fc;
  FrameGroundTruth ta, tb, tc;
  for (int k = 0; k < 2; ++k) {
    a.render(s.scene(), 0, fa, ta);
    b.render(s.scene(), 0, fb, tb);
    c.render(s.scene(), 0, fc, tc);
    EXPECT_EQ(fa.depth, fb.depth);
    EXPECT_EQ(fa.bgr, fb.bgr);
    EXPECT_NE(fa.depth, fc.depth);
    EXPECT_EQ(ta.label, tc.label);  // ground truth does not depend on the noise
  }
}

TEST(Renderer, BalloonColourIsDistinctFromItsSurroundings) {
  StillScene s;
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth truth;
  r.render(s.scene(), 0, frame, truth);
  // Mean redness (R − (G + B)/2) of object vs background pixels.
  double obj = 0.0, bg = 0.0, n_obj = 0.0, n_bg = 0.0;
  for (std::size_t i = 0; i < truth.label.size(); ++i) {
    const double red = frame.bgr[3 * i + 2] - 0.5 * (frame.bgr[3 * i] + frame.bgr[3 * i + 1]);
    if (truth.is_object(i)) {
      obj += red;
      n_obj += 1.0;
    } else {
      bg += red;
      n_bg += 1.0;
    }
  }
  EXPECT_GT(obj / n_obj, bg / n_bg + 60.0);
  // Shading: the balloon is not one flat colour.
  int lo = 255, hi = 0;
  for (std::size_t i = 0; i < truth.label.size(); ++i) {
    if (!truth.is_object(i)) continue;
    lo = std::min<int>(lo, frame.bgr[3 * i + 2]);
    hi = std::max<int>(hi, frame.bgr[3 * i + 2]);
  }
  EXPECT_GT(hi - lo, 40);
}

TEST(Renderer, DentPushesTheSurfaceAwayFromTheCamera) {
  StillScene s;
  s.sc.camera.noise = noise_off();
  Renderer r(s.sc.camera, s.sc.object, s.sc.scene);
  host::RgbdFrame frame;
  FrameGroundTruth flat, dented;
  SceneState scene = s.scene();
  r.render(scene, 0, frame, flat);
  scene.dent.depth_m = 0.01;
  scene.dent.direction_base = Eigen::Vector3d::UnitZ();
  scene.dent.angular_radius_rad = 0.3;
  r.render(scene, 1, frame, dented);
  // The pixel that sees the pole: 1 cm lower there, so deeper along the ray.
  const host::CameraModel& m = r.camera_model();
  const Eigen::Vector3d pole_c = m.T_base_camera.inverse() * Eigen::Vector3d(0.26, 0.025, 0.18);
  const int u = static_cast<int>(std::lround(m.intrinsics.fx * pole_c.x() / pole_c.z() + m.intrinsics.cx));
  const int v = static_cast<int>(std::lround(m.intrinsics.fy * pole_c.y() / pole_c.z() + m.intrinsics.cy));
  const std::size_t i = static_cast<std::size_t>(v * m.intrinsics.width + u);
  ASSERT_TRUE(flat.is_object(i));
  ASSERT_TRUE(dented.is_object(i));
  EXPECT_GT(dented.depth_m[i] - flat.depth_m[i], 0.004);
  // Far from the dent nothing changes.
  std::size_t changed_far = 0;
  for (std::size_t k = 0; k < flat.depth_m.size(); ++k) {
    if (flat.is_object(k) && std::abs(static_cast<double>(k % 640) - u) > 150) {
      changed_far += flat.depth_m[k] != dented.depth_m[k];
    }
  }
  EXPECT_EQ(changed_far, 0u);
}

}  // namespace
}  // namespace imp::sim
