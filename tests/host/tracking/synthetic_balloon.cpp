#include "synthetic_balloon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace imp::host::testing {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Ray o + s d (|d| = 1) against the upper half (z ≥ centre z) of the ellipsoid centred at c
/// with semi-axes `axes` along the base frame's axes (a hemisphere when they are equal).
double hit_dome(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                const Eigen::Vector3d& axes) {
  // In coordinates scaled by the semi-axes the dome is the unit sphere: |o' + s d'|² = 1.
  const Eigen::Vector3d os = (o - c).cwiseQuotient(axes);
  const Eigen::Vector3d ds = d.cwiseQuotient(axes);
  const double a = ds.squaredNorm();
  const double b = os.dot(ds);
  const double disc = b * b - a * (os.squaredNorm() - 1.0);
  if (disc < 0.0) return kInf;
  const double q = std::sqrt(disc);
  for (double s : {(-b - q) / a, (-b + q) / a}) {
    if (s > 0.0 && (o + s * d).z() >= c.z()) return s;
  }
  return kInf;
}

double hit_cylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& p,
                    const Eigen::Vector3d& axis, double r) {
  const Eigen::Vector3d a = axis.normalized();
  const Eigen::Vector3d dp = d - d.dot(a) * a;
  const Eigen::Vector3d op = (o - p) - (o - p).dot(a) * a;
  const double qa = dp.squaredNorm();
  const double qb = 2.0 * dp.dot(op);
  const double qc = op.squaredNorm() - r * r;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (qa < 1e-12 || disc < 0.0) return kInf;
  const double s = (-qb - std::sqrt(disc)) / (2.0 * qa);
  return s > 0.0 ? s : kInf;
}

double hit_table(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double z) {
  if (std::abs(d.z()) < 1e-9) return kInf;
  const double s = (z - o.z()) / d.z();
  return s > 0.0 ? s : kInf;
}

}  // namespace

double BalloonScene::radius(double t_s) const {
  const double mid = 0.5 * (r_min_m + r_max_m);
  const double amp = 0.5 * (r_max_m - r_min_m);
  return mid - amp * std::cos(2.0 * std::numbers::pi * frequency_hz * t_s);
}

Eigen::Vector3d BalloonScene::semi_axes(double t_s) const {
  const double r = radius(t_s);
  const double e = squeeze * std::sin(2.0 * std::numbers::pi * frequency_hz * t_s);
  return {r * (1.0 + e), r * (1.0 - e), r};
}

double BalloonScene::radial_error(double t_s, const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - centre_m;
  const double n = d.norm();
  if (n == 0.0) return -radius(t_s);
  // The surface point in direction u is ρ·u with Σ (ρ u_i / a_i)² = 1.
  const double rho = 1.0 / (d / n).cwiseQuotient(semi_axes(t_s)).norm();
  return n - rho;
}

CameraModel BalloonScene::camera() const {
  CameraModel cam;
  const Eigen::Vector3d target = centre_m + Eigen::Vector3d(0.0, 0.0, 0.04);
  const Eigen::Vector3d z = (target - eye_m).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                                      // image down
  cam.T_base_camera.linear().col(0) = x;
  cam.T_base_camera.linear().col(1) = y;
  cam.T_base_camera.linear().col(2) = z;
  cam.T_base_camera.translation() = eye_m;
  return cam;
}

SyntheticFrame make_frame(const BalloonScene& scene, double t_s, bool with_depth,
                          std::mt19937& rng) {
  SyntheticFrame f;
  f.radius_m = scene.radius(t_s);
  const Eigen::Vector3d axes = scene.semi_axes(t_s);
  f.cloud.capture_time_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
  const CameraModel cam = scene.camera();
  const PinholeIntrinsics& k = cam.intrinsics;
  const Eigen::Matrix3d r = cam.T_base_camera.linear();
  const Eigen::Vector3d o = cam.T_base_camera.translation();
  std::normal_distribution<double> noise(0.0, scene.depth_noise_m);
  const auto ray = [&](int u, int v) {
    const Eigen::Vector3d d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
    return Eigen::Vector3d((r * d_cam).normalized());
  };
  // depth along the optical axis of the first hit, and whether the balloon is that hit
  const auto cast = [&](int u, int v, double& z, bool& balloon, bool& behind_occluder) {
    const Eigen::Vector3d d = ray(u, v);
    const double sb = hit_dome(o, d, scene.centre_m, axes);
    const double so = scene.occluder ? hit_cylinder(o, d, scene.occluder_point_m,
                                                    scene.occluder_axis, scene.occluder_radius_m)
                                     : kInf;
    const double st = hit_table(o, d, scene.centre_m.z());
    const double s = std::min({sb, so, st});
    balloon = std::isfinite(sb) && sb <= s;
    behind_occluder = std::isfinite(sb) && so < sb;
    const Eigen::Vector3d d_cam = r.transpose() * d;
    z = std::isfinite(s) ? s * d_cam.z() : 0.0;
    return d;
  };
  if (with_depth) {
    f.depth.assign(static_cast<std::size_t>(k.width) * static_cast<std::size_t>(k.height), 0);
    for (int v = 0; v < k.height; ++v) {
      for (int u = 0; u < k.width; ++u) {
        double z = 0.0;
        bool balloon = false, behind = false;
        (void)cast(u, v, z, balloon, behind);
        if (balloon) z += noise(rng);
        f.depth[static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) +
                static_cast<std::size_t>(u)] =
            static_cast<std::uint16_t>(std::clamp(std::lround(z / cam.depth_unit_m), 0L, 65535L));
      }
    }
  }
  // Cloud on a stride grid: mask first, then weights from the distance to the mask contour.
  const int s = scene.stride_px;
  const int gw = k.width / s;
  const int gh = k.height / s;
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(gw * gh), 0);
  std::vector<Eigen::Vector3d> hit(mask.size());
  std::size_t balloon_rays = 0, hidden_rays = 0;
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      double z = 0.0;
      bool balloon = false, behind = false;
      const Eigen::Vector3d d = cast(gu * s, gv * s, z, balloon, behind);
      if (behind) ++hidden_rays;
      if (!balloon) continue;
      ++balloon_rays;
      const std::size_t i = static_cast<std::size_t>(gv * gw + gu);
      mask[i] = 1;
      const Eigen::Vector3d d_cam = r.transpose() * d;
      const double z_noisy = z + noise(rng);
      hit[i] = o + d * (z_noisy / d_cam.z());
    }
  }
  f.occluded_fraction = static_cast<double>(hidden_rays) /
                        static_cast<double>(std::max<std::size_t>(1, balloon_rays + hidden_rays));
  const int c = scene.contour_px;
  for (int gv = 0; gv < gh; ++gv) {
    for (int gu = 0; gu < gw; ++gu) {
      const std::size_t i = static_cast<std::size_t>(gv * gw + gu);
      if (mask[i] == 0) continue;
      int dist = c + 1;
      for (int dv = -c; dv <= c; ++dv) {
        for (int du = -c; du <= c; ++du) {
          const int qu = gu + du, qv = gv + dv;
          const bool outside = qu < 0 || qv < 0 || qu >= gw || qv >= gh ||
                               mask[static_cast<std::size_t>(qv * gw + qu)] == 0;
          if (outside) dist = std::min(dist, std::max(std::abs(du), std::abs(dv)));
        }
      }
      const double w = std::clamp(0.2 + 0.8 * (dist - 1) / std::max(1, c), 0.2, 1.0);
      f.cloud.points.push_back(hit[i].cast<float>());
      f.cloud.weights.push_back(static_cast<float>(w));
      f.cloud.pixels.push_back(static_cast<std::uint32_t>(gv * s * k.width + gu * s));
    }
  }
  if (scene.outlier_fraction > 0.0) {
    const auto n_out = static_cast<std::size_t>(scene.outlier_fraction *
                                                static_cast<double>(f.cloud.points.size()));
    std::uniform_int_distribution<std::size_t> pick(0, f.cloud.points.size() - 1);
    std::uniform_real_distribution<double> off(0.01, 0.04);
    std::uniform_real_distribution<double> box(-0.15, 0.15);
    for (std::size_t j = 0; j < n_out; ++j) {
      Eigen::Vector3d p;
      if (j % 2 == 0) {  // in front of the surface, towards the camera (mask leaking)
        const Eigen::Vector3d q = f.cloud.points[pick(rng)].cast<double>();
        p = q + off(rng) * (o - q).normalized();
      } else {  // scattered around the object
        p = scene.centre_m + Eigen::Vector3d(box(rng), box(rng), 0.5 * box(rng) + 0.075);
      }
      f.cloud.points.push_back(p.cast<float>());
      f.cloud.weights.push_back(1.0f);
      f.cloud.pixels.push_back(0);
    }
  }
  return f;
}

}  // namespace imp::host::testing
