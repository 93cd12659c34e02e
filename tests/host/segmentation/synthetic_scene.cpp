#include "tests/host/segmentation/synthetic_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace imp::host::test {
namespace {

constexpr double kNoHit = std::numeric_limits<double>::infinity();

enum class Surface { kNone, kWall, kTable, kBalloon, kRobot };

struct Hit {
  double t = kNoHit;
  Surface surface = Surface::kNone;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// Nearest intersection of the ray o + t·d (|d| = 1, t > 0) with a capsule.
double intersect_capsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Capsule& c,
                         Eigen::Vector3d& normal) {
  const Eigen::Vector3d ba = c.b_base_m - c.a_base_m;
  const Eigen::Vector3d oa = o - c.a_base_m;
  const double baba = ba.dot(ba);
  const double bard = ba.dot(d);
  const double baoa = ba.dot(oa);
  const double rdoa = d.dot(oa);
  const double oaoa = oa.dot(oa);
  const double r2 = c.radius_m * c.radius_m;
  double t = kNoHit;
  const double a = baba - bard * bard;
  if (a > 1e-12) {
    const double b = baba * rdoa - baoa * bard;
    const double cc = baba * oaoa - baoa * baoa - r2 * baba;
    const double h = b * b - a * cc;
    if (h >= 0.0) {
      const double tb = (-b - std::sqrt(h)) / a;
      const double y = baoa + tb * bard;
      if (tb > 0.0 && y > 0.0 && y < baba) t = tb;
    }
  }
  if (t == kNoHit) {
    for (const Eigen::Vector3d* end : {&c.a_base_m, &c.b_base_m}) {
      const Eigen::Vector3d oc = o - *end;
      const double b = d.dot(oc);
      const double h = b * b - (oc.dot(oc) - r2);
      if (h > 0.0) {
        const double ts = -b - std::sqrt(h);
        if (ts > 0.0) t = std::min(t, ts);
      }
    }
  }
  if (t < kNoHit) {
    const Eigen::Vector3d p = o + t * d;
    const double s = std::clamp((p - c.a_base_m).dot(ba) / baba, 0.0, 1.0);
    normal = (p - (c.a_base_m + s * ba)).normalized();
  }
  return t;
}

Hit cast(const SyntheticScene& sc, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
         bool with_robot) {
  Hit hit;
  const double table_z = sc.balloon_centre_base_m.z();
  // Wall: the plane x = 0.75 m facing the camera.
  if (d.x() > 1e-9) {
    const double t = (0.75 - o.x()) / d.x();
    if (t > 0.0) hit = {t, Surface::kWall, -Eigen::Vector3d::UnitX()};
  }
  // Table: z = table_z for x < 0.75.
  if (d.z() < -1e-9) {
    const double t = (table_z - o.z()) / d.z();
    const Eigen::Vector3d p = o + t * d;
    if (t > 0.0 && t < hit.t && p.x() < 0.75 && std::abs(p.y()) < 0.6) {
      hit = {t, Surface::kTable, Eigen::Vector3d::UnitZ()};
    }
  }
  // Balloon: the upper hemisphere.
  {
    const Eigen::Vector3d oc = o - sc.balloon_centre_base_m;
    const double b = oc.dot(d);
    const double h = b * b - (oc.dot(oc) - sc.balloon_radius_m * sc.balloon_radius_m);
    if (h >= 0.0) {
      const double t = -b - std::sqrt(h);
      const Eigen::Vector3d p = o + t * d;
      if (t > 0.0 && t < hit.t && p.z() >= table_z) {
        hit = {t, Surface::kBalloon, (p - sc.balloon_centre_base_m).normalized()};
      }
    }
  }
  if (with_robot) {
    for (const Capsule& c : sc.robot) {
      Eigen::Vector3d n;
      const double t = intersect_capsule(o, d, c, n);
      if (t < hit.t) hit = {t, Surface::kRobot, n};
    }
  }
  return hit;
}

Eigen::Vector3d albedo(Surface s, const Eigen::Vector3d& p) {
  switch (s) {
    case Surface::kBalloon: return {50.0, 70.0, 205.0};  // BGR: red
    case Surface::kRobot: return {48.0, 46.0, 52.0};
    case Surface::kTable: {
      const double grain = 0.5 + 0.5 * std::sin(55.0 * p.x() + 6.0 * std::sin(9.0 * p.y()));
      const bool check = (static_cast<int>(std::floor(p.x() / 0.1)) +
                          static_cast<int>(std::floor(p.y() / 0.1))) % 2 == 0;
      return Eigen::Vector3d(95.0, 125.0, 150.0) * (0.85 + 0.2 * grain) +
             Eigen::Vector3d::Constant(check ? 12.0 : -12.0);
    }
    case Surface::kWall: {
      const double stripe = 0.5 + 0.5 * std::sin(20.0 * p.y());
      return Eigen::Vector3d(170.0, 180.0, 175.0) + Eigen::Vector3d(20.0, 10.0, -15.0) * stripe;
    }
    case Surface::kNone: break;
  }
  return {0.0, 0.0, 0.0};
}

}  // namespace

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // right
  const Eigen::Vector3d y = z.cross(x);                                      // down
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

std::vector<Capsule> default_arm(const SyntheticScene& scene, double hover_m, double sweep) {
  const Eigen::Vector3d pole =
      scene.balloon_centre_base_m + Eigen::Vector3d(0.0, 0.0, scene.balloon_radius_m);
  const Eigen::Vector3d tip = pole + Eigen::Vector3d(-0.01, 0.05 * sweep, hover_m);
  const Eigen::Vector3d wrist = tip + Eigen::Vector3d(-0.05, 0.01 * sweep, 0.06);
  const Eigen::Vector3d elbow(0.05, 0.03 * sweep, 0.36);
  const Eigen::Vector3d shoulder(0.0, 0.0, 0.12);
  return {{Eigen::Vector3d(0.0, 0.0, 0.0), shoulder, 0.035},
          {shoulder, elbow, 0.03},
          {elbow, wrist, 0.028},
          {wrist, tip, 0.022}};
}

SyntheticFrame render(const SyntheticScene& sc, std::uint64_t sequence,
                      std::int64_t capture_time_ns) {
  SyntheticFrame out;
  RgbdFrame& f = out.frame;
  f.sequence = sequence;
  f.capture_time_ns = capture_time_ns;
  f.camera.intrinsics = sc.intrinsics;
  f.camera.T_base_camera = look_at(sc.camera_base_m, sc.look_at_base_m);
  f.camera.depth_unit_m = 0.001;
  const int w = sc.intrinsics.width;
  const int h = sc.intrinsics.height;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  f.depth.assign(n, 0);
  f.bgr.assign(3 * n, 0);
  out.object.reshape(w, h);
  out.robot.reshape(w, h);

  std::mt19937_64 rng(sc.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Eigen::Matrix3d R = f.camera.T_base_camera.linear();
  const Eigen::Vector3d o = f.camera.T_base_camera.translation();
  const Eigen::Vector3d light =
      (sc.camera_base_m - sc.balloon_centre_base_m + Eigen::Vector3d(0.1, 0.3, 0.6)).normalized();
  const double cos_hole = std::cos(sc.grazing_hole_deg * std::numbers::pi / 180.0);
  std::size_t balloon_total = 0;
  std::size_t balloon_hidden = 0;

  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) +
                            static_cast<std::size_t>(u);
      const Eigen::Vector3d d_cam((u - sc.intrinsics.cx) / sc.intrinsics.fx,
                                  (v - sc.intrinsics.cy) / sc.intrinsics.fy, 1.0);
      const Eigen::Vector3d d_cam_unit = d_cam.normalized();
      const Eigen::Vector3d d = R * d_cam_unit;
      const Hit hit = cast(sc, o, d, true);
      if (!sc.robot.empty()) {
        const Hit bare = cast(sc, o, d, false);
        if (bare.surface == Surface::kBalloon) {
          ++balloon_total;
          if (hit.surface == Surface::kRobot) ++balloon_hidden;
        }
      } else if (hit.surface == Surface::kBalloon) {
        ++balloon_total;
      }
      if (hit.surface == Surface::kNone) continue;
      if (hit.surface == Surface::kBalloon) out.object.data[i] = Mask::kObject;
      if (hit.surface == Surface::kRobot) out.robot.data[i] = Mask::kObject;

      const Eigen::Vector3d p = o + hit.t * d;
      const double shade = 0.3 + 0.7 * std::max(0.0, hit.normal.dot(light));
      const Eigen::Vector3d c = albedo(hit.surface, p) * shade;
      for (int k = 0; k < 3; ++k) {
        const double noisy = c(k) + sc.colour_noise * gauss(rng);
        f.bgr[3 * i + static_cast<std::size_t>(k)] =
            static_cast<std::uint8_t>(std::clamp(std::lround(noisy), 0L, 255L));
      }
      const double z = hit.t * d_cam_unit.z();
      const double incidence = -d.dot(hit.normal);
      const bool hole = incidence < cos_hole || uniform(rng) < sc.dropout_probability;
      const double zn = z + sc.depth_noise_a * z * z * gauss(rng);
      if (!hole && zn > 0.0 && zn < 65.0) {
        f.depth[i] = static_cast<std::uint16_t>(std::lround(zn / 0.001));
      }
    }
  }
  out.occluded_fraction =
      balloon_total == 0 ? 0.0
                         : static_cast<double>(balloon_hidden) / static_cast<double>(balloon_total);
  return out;
}

std::vector<SyntheticFrame> breathing_sequence(int n, std::uint64_t seed) {
  std::vector<SyntheticFrame> frames;
  frames.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t_s = k / 30.0;
    SyntheticScene sc;
    sc.seed = seed + static_cast<std::uint64_t>(k);
    sc.balloon_radius_m = 0.10 + 0.005 * (1.0 - std::cos(2.0 * std::numbers::pi * 0.5 * t_s));
    sc.robot = default_arm(sc, 0.03, -0.6 + 0.4 * std::sin(2.0 * std::numbers::pi * 0.4 * t_s));
    frames.push_back(render(sc, static_cast<std::uint64_t>(k),
                            static_cast<std::int64_t>(std::llround(t_s * 1e9))));
  }
  return frames;
}

}  // namespace imp::host::test
