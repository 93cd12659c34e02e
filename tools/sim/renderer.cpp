#include "tools/sim/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "tools/sim/internal.hpp"

namespace imp::sim {
namespace {

constexpr double kNearM = 1e-3;        // corners nearer than this: the primitive spans the image
constexpr int kGaussianBits = 12;      // 4096-entry table of N(0,1) quantiles
constexpr double kDentStepM = 0.0005;  // march step along the ray inside the dent cap [m]
constexpr float kNoSurface = std::numeric_limits<float>::infinity();

using detail::splitmix64;

inline std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

// xoshiro256** (Blackman and Vigna): fast, 256-bit state, good statistical quality.
inline std::uint64_t next_random(std::array<std::uint64_t, 4>& s) {
  const std::uint64_t result = rotl(s[1] * 5, 7) * 9;
  const std::uint64_t t = s[1] << 17;
  s[2] ^= s[0];
  s[3] ^= s[1];
  s[1] ^= s[2];
  s[0] ^= s[3];
  s[2] ^= t;
  s[3] = rotl(s[3], 45);
  return result;
}

// Φ⁻¹(p) by bisection on the normal CDF (used once, to fill the table).
double normal_quantile(double p) {
  double lo = -12.0;
  double hi = 12.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double cdf = 0.5 * std::erfc(-mid / std::numbers::sqrt2);
    (cdf < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::uint64_t mix_hash(std::int64_t a, std::int64_t b) {
  std::uint64_t x = static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ull ^
                    (static_cast<std::uint64_t>(b) + 0x632BE59BD9B4E019ull);
  return splitmix64(x);
}

// Smallest and largest t of o + t·d on the sphere (c, r); false when the line misses it.
bool ray_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                double r, double& t_near, double& t_far) {
  const Eigen::Vector3d oc = o - c;
  const double a = d.squaredNorm();
  const double b = d.dot(oc);
  const double cc = oc.squaredNorm() - r * r;
  const double disc = b * b - a * cc;
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  t_near = (-b - s) / a;
  t_far = (-b + s) / a;
  return true;
}

// First hit t > 0 of a ray (local frame) with a capped cylinder of axis z; n_local its normal.
bool ray_cylinder_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double h,
                        double& t_hit, Eigen::Vector3d& n_local) {
  bool found = false;
  t_hit = std::numeric_limits<double>::infinity();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-18) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double z = o.z() + t * d.z();
      if (t > 0.0 && std::abs(z) <= h) {
        t_hit = t;
        n_local = Eigen::Vector3d(o.x() + t * d.x(), o.y() + t * d.y(), 0.0) / r;
        found = true;
      }
    }
  }
  if (std::abs(d.z()) > 1e-18) {
    for (double side : {-1.0, 1.0}) {
      const double t = (side * h - o.z()) / d.z();
      if (t <= 0.0 || t >= t_hit) continue;
      const double x = o.x() + t * d.x();
      const double y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) {
        t_hit = t;
        n_local = Eigen::Vector3d(0.0, 0.0, side);
        found = true;
      }
    }
  }
  return found;
}

// First hit t > 0 of a ray (local frame) entering the box [−e, e] from outside.
bool ray_box_local(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& e,
                   double& t_hit, Eigen::Vector3d& n_local) {
  double t0 = -std::numeric_limits<double>::infinity();
  double t1 = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-18) {
      if (std::abs(o[i]) > e[i]) return false;
      continue;
    }
    double ta = (-e[i] - o[i]) / d[i];
    double tb = (e[i] - o[i]) / d[i];
    double s = -1.0;
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      axis = i;
      sign = s;
    }
    t1 = std::min(t1, tb);
  }
  if (t0 > t1 || t0 <= 0.0 || axis < 0) return false;
  t_hit = t0;
  n_local = Eigen::Vector3d::Zero();
  n_local[axis] = sign;
  return true;
}

using detail::vec;

const Eigen::Vector3d kRobotAlbedo(48.0, 46.0, 44.0);  // matte black-grey links (BGR)
const Eigen::Vector3d kTipAlbedo(150.0, 150.0, 150.0);  // bare metal tip
const Eigen::Vector3d kPlatformAlbedo(178.0, 186.0, 190.0);

}  // namespace

Renderer::Renderer(const CameraConfig& camera, const ObjectConfig& object,
                   const SceneConfig& scene)
    : camera_(camera), object_(object), scene_(scene), model_(camera.model()) {
  width_ = camera.intrinsics.width;
  height_ = camera.intrinsics.height;
  if (width_ <= 0 || height_ <= 0) {
    throw std::invalid_argument("renderer: image size must be positive, got " +
                                std::to_string(width_) + "x" + std::to_string(height_));
  }
  origin_base_m_ = model_.T_base_camera.translation();
  R_base_camera_ = model_.T_base_camera.linear();
  center_base_m_ = vec(object.center_base_m);
  light_base_ = vec(scene.light_direction_base).normalized();
  for (int i = 0; i < 3; ++i) {
    if (origin_base_m_[i] <= scene.room_min_base_m[static_cast<std::size_t>(i)] ||
        origin_base_m_[i] >= scene.room_max_base_m[static_cast<std::size_t>(i)]) {
      throw std::invalid_argument(
          "renderer: camera.position_base_m must lie inside the room "
          "(scene.room_min_base_m .. scene.room_max_base_m)");
    }
  }

  std::uint64_t seed = static_cast<std::uint64_t>(camera.seed);
  for (auto& s : rng_) s = splitmix64(seed);

  // Equiprobable quantiles, rescaled to unit standard deviation (the table truncates at ±3.4σ).
  const std::size_t n = std::size_t{1} << kGaussianBits;
  gaussian_table_.resize(n);
  std::vector<double> q(n);
  double var = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = normal_quantile((static_cast<double>(i) + 0.5) / static_cast<double>(n));
    var += q[i] * q[i];
  }
  const double scale = 1.0 / std::sqrt(var / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) gaussian_table_[i] = static_cast<float>(q[i] * scale);

  const std::size_t pixels = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  static_depth_.assign(pixels, kNoSurface);
  static_cos_incidence_.assign(pixels, 0.0f);
  static_bgr_.assign(3 * pixels, 0.0f);
  depth_.resize(pixels);
  cos_incidence_.resize(pixels);
  bgr_.resize(3 * pixels);
  label_.resize(pixels);
  cast_static();
}

Eigen::Vector3d Renderer::pixel_ray_base(double u, double v) const {
  const double xn = (u - camera_.intrinsics.cx) / camera_.intrinsics.fx;
  const double yn = (v - camera_.intrinsics.cy) / camera_.intrinsics.fy;
  return R_base_camera_ * Eigen::Vector3d(xn, yn, 1.0);
}

void Renderer::write_pixel(std::size_t i, float z, PixelLabel label, const Eigen::Vector3d& normal,
                           const Eigen::Vector3d& ray, const Eigen::Vector3d& albedo) {
  depth_[i] = z;
  label_[i] = static_cast<std::uint8_t>(label);
  cos_incidence_[i] = static_cast<float>(std::max(0.0, -normal.dot(ray) / ray.norm()));
  const double shade = scene_.ambient + (1.0 - scene_.ambient) * std::max(0.0, normal.dot(light_base_));
  for (int c = 0; c < 3; ++c) bgr_[3 * i + static_cast<std::size_t>(c)] = static_cast<float>(albedo[c] * shade);
}

void Renderer::cast_static() {
  const Eigen::Vector3d room_min = vec(scene_.room_min_base_m);
  const Eigen::Vector3d room_max = vec(scene_.room_max_base_m);
  // The platform: a box from the floor to the balloon's base plane, centred under the balloon.
  const Eigen::Vector3d plat_half(0.5 * scene_.platform_size_m[0], 0.5 * scene_.platform_size_m[1],
                                  0.5 * (center_base_m_.z() - room_min.z()));
  const Eigen::Vector3d plat_center(center_base_m_.x(), center_base_m_.y(),
                                    0.5 * (center_base_m_.z() + room_min.z()));
  const bool has_platform = plat_half.minCoeff() > 0.0;
  const Eigen::Vector3d& o = origin_base_m_;

  for (int v = 0; v < height_; ++v) {
    for (int u = 0; u < width_; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) +
                            static_cast<std::size_t>(u);
      const Eigen::Vector3d d = pixel_ray_base(u, v);
      // Room, seen from inside: the nearest exit face.
      double t = std::numeric_limits<double>::infinity();
      int face = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-18) continue;
        const double ta = ((d[a] > 0.0 ? room_max[a] : room_min[a]) - o[a]) / d[a];
        if (ta < t) {
          t = ta;
          face = d[a] > 0.0 ? a + 3 : a;
        }
      }
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[face % 3] = face >= 3 ? -1.0 : 1.0;
      const Eigen::Vector3d p = o + t * d;
      Eigen::Vector3d albedo;
      if (face == 2) {
        // Floor: 0.2 m tiles in two warm tones with a per-tile variation.
        const auto ix = static_cast<std::int64_t>(std::floor(p.x() / 0.2));
        const auto iy = static_cast<std::int64_t>(std::floor(p.y() / 0.2));
        const double jitter = static_cast<double>(mix_hash(ix, iy) % 29) - 14.0;
        albedo = ((ix + iy) % 2 == 0) ? Eigen::Vector3d(120.0, 150.0, 176.0)
                                      : Eigen::Vector3d(72.0, 98.0, 132.0);
        albedo += Eigen::Vector3d::Constant(jitter);
      } else if (face == 5) {
        albedo = Eigen::Vector3d(205.0, 205.0, 200.0);  // ceiling
      } else {
        // Walls: a vertical gradient with faint horizontal bands.
        const double h = (p.z() - room_min.z()) / (room_max.z() - room_min.z());
        const double band = 12.0 * std::sin(2.0 * std::numbers::pi * p.z() / 0.35);
        albedo = Eigen::Vector3d(170.0 - 50.0 * h + band, 168.0 - 30.0 * h + band, 150.0 + band);
      }
      if (has_platform) {
        double tp;
        Eigen::Vector3d np;
        if (ray_box_local(o - plat_center, d, plat_half, tp, np) && tp < t) {
          t = tp;
          n = np;
          albedo = kPlatformAlbedo;
        }
      }
      write_pixel(i, static_cast<float>(t), PixelLabel::kBackground, n, d, albedo);
      static_depth_[i] = depth_[i];
      static_cos_incidence_[i] = cos_incidence_[i];
      for (std::size_t c = 0; c < 3; ++c) static_bgr_[3 * i + c] = bgr_[3 * i + c];
    }
  }
}

bool Renderer::screen_bounds(const Eigen::Vector3d* corners, int count, int& u0, int& u1, int& v0,
                             int& v1) const {
  double umin = std::numeric_limits<double>::infinity();
  double umax = -umin;
  double vmin = umin;
  double vmax = -umin;
  const auto& k = camera_.intrinsics;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d pc = R_base_camera_.transpose() * (corners[i] - origin_base_m_);
    if (pc.z() < kNearM) {  // the primitive reaches behind the camera: scan the whole image
      u0 = 0;
      v0 = 0;
      u1 = width_;
      v1 = height_;
      return true;
    }
    const double u = k.fx * pc.x() / pc.z() + k.cx;
    const double v = k.fy * pc.y() / pc.z() + k.cy;
    umin = std::min(umin, u);
    umax = std::max(umax, u);
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
  }
  u0 = std::max(0, static_cast<int>(std::floor(umin)) - 1);
  v0 = std::max(0, static_cast<int>(std::floor(vmin)) - 1);
  u1 = std::min(width_, static_cast<int>(std::ceil(umax)) + 2);
  v1 = std::min(height_, static_cast<int>(std::ceil(vmax)) + 2);
  return u0 < u1 && v0 < v1;
}

void Renderer::cast_balloon(const SceneState& scene) {
  const double R = scene.radius_m;
  const Eigen::Vector3d& c = center_base_m_;
  const Eigen::Vector3d& o = origin_base_m_;
  std::array<Eigen::Vector3d, 8> corners;
  for (int i = 0; i < 8; ++i) {
    corners[static_cast<std::size_t>(i)] =
        c + Eigen::Vector3d((i & 1) ? R : -R, (i & 2) ? R : -R, (i & 4) ? R : 0.0);
  }
  int u0, u1, v0, v1;
  if (!screen_bounds(corners.data(), 8, u0, u1, v0, v1)) return;

  const Dent& dent = scene.dent;
  const bool dented = dent.depth_m > 0.0;
  const double cos_dent = std::cos(std::min(dent.angular_radius_rad, std::numbers::pi));
  const Eigen::Vector3d albedo = vec(object_.albedo_bgr);
  // Signed distance-like function of the dented surface: > 0 outside, < 0 inside.
  auto surface_f = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p - c;
    const double r = q.norm();
    return r - dented_radius_m(dent, R, q.dot(dent.direction_base) / r);
  };

  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) {
      const Eigen::Vector3d d = pixel_ray_base(u, v);
      double t0, t1;
      if (!ray_sphere(o, d, c, R, t0, t1) || t0 <= 0.0) continue;
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) +
                            static_cast<std::size_t>(u);
      if (t0 >= depth_[i]) continue;
      Eigen::Vector3d p = o + t0 * d;
      if (p.z() < c.z()) continue;  // below the base plane: hidden by the platform
      double t = t0;
      Eigen::Vector3d n = (p - c) / R;
      if (dented && n.dot(dent.direction_base) > cos_dent) {
        // Inside the dent cap: march inwards to the first sign change, then bisect.
        const double step = kDentStepM / d.norm();
        double ta = t0;
        double tb = -1.0;
        for (double tt = t0 + step; tt <= t1; tt += step) {
          if (surface_f(o + tt * d) < 0.0) {
            tb = tt;
            break;
          }
          ta = tt;
        }
        if (tb < 0.0) continue;  // the ray passes through the dent's hollow only
        for (int it = 0; it < 50; ++it) {
          const double tm = 0.5 * (ta + tb);
          (surface_f(o + tm * d) > 0.0 ? ta : tb) = tm;
        }
        t = 0.5 * (ta + tb);
        p = o + t * d;
        if (p.z() < c.z()) continue;
        constexpr double kEps = 1e-6;
        Eigen::Vector3d g;
        for (int a = 0; a < 3; ++a) {
          Eigen::Vector3d e = Eigen::Vector3d::Zero();
          e[a] = kEps;
          g[a] = surface_f(p + e) - surface_f(p - e);
        }
        n = g.normalized();
      }
      if (t >= depth_[i]) continue;
      write_pixel(i, static_cast<float>(t), PixelLabel::kObject, n, d, albedo);
    }
  }
}

void Renderer::cast_robot(const SceneState& scene) {
  const Eigen::Vector3d& o = origin_base_m_;
  const auto& k = camera_.intrinsics;
  // Ray of pixel (u, v) in a primitive's local frame: A·u + B·v + C (linear in u and v).
  auto local_ray_basis = [&](const Eigen::Matrix3d& R_geom_base, Eigen::Vector3d& A,
                             Eigen::Vector3d& B, Eigen::Vector3d& C) {
    const Eigen::Matrix3d M = R_geom_base * R_base_camera_;
    A = M.col(0) / k.fx;
    B = M.col(1) / k.fy;
    C = M.col(2) - A * k.cx - B * k.cy;
  };
  auto index = [&](int u, int v) {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(u);
  };

  for (const CylinderShape& cyl : scene.robot.cylinders) {
    const Eigen::Matrix3d Rt = cyl.T_base_geom.linear().transpose();
    const Eigen::Vector3d ol = Rt * (o - cyl.T_base_geom.translation());
    std::array<Eigen::Vector3d, 8> corners;
    for (int i = 0; i < 8; ++i) {
      corners[static_cast<std::size_t>(i)] =
          cyl.T_base_geom * Eigen::Vector3d((i & 1) ? cyl.radius_m : -cyl.radius_m,
                                            (i & 2) ? cyl.radius_m : -cyl.radius_m,
                                            (i & 4) ? cyl.half_length_m : -cyl.half_length_m);
    }
    int u0, u1, v0, v1;
    if (!screen_bounds(corners.data(), 8, u0, u1, v0, v1)) continue;
    Eigen::Vector3d A, B, C;
    local_ray_basis(Rt, A, B, C);
    for (int v = v0; v < v1; ++v) {
      for (int u = u0; u < u1; ++u) {
        const Eigen::Vector3d dl = A * u + B * v + C;
        double t;
        Eigen::Vector3d nl;
        if (!ray_cylinder_local(ol, dl, cyl.radius_m, cyl.half_length_m, t, nl)) continue;
        const std::size_t i = index(u, v);
        if (t >= depth_[i]) continue;
        write_pixel(i, static_cast<float>(t), PixelLabel::kRobot, cyl.T_base_geom.linear() * nl,
                    pixel_ray_base(u, v), kRobotAlbedo);
      }
    }
  }
  for (const BoxShape& box : scene.robot.boxes) {
    const Eigen::Matrix3d Rt = box.T_base_geom.linear().transpose();
    const Eigen::Vector3d ol = Rt * (o - box.T_base_geom.translation());
    std::array<Eigen::Vector3d, 8> corners;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d& e = box.half_extents_m;
      corners[static_cast<std::size_t>(i)] =
          box.T_base_geom *
          Eigen::Vector3d((i & 1) ? e.x() : -e.x(), (i & 2) ? e.y() : -e.y(), (i & 4) ? e.z() : -e.z());
    }
    int u0, u1, v0, v1;
    if (!screen_bounds(corners.data(), 8, u0, u1, v0, v1)) continue;
    Eigen::Vector3d A, B, C;
    local_ray_basis(Rt, A, B, C);
    for (int v = v0; v < v1; ++v) {
      for (int u = u0; u < u1; ++u) {
        const Eigen::Vector3d dl = A * u + B * v + C;
        double t;
        Eigen::Vector3d nl;
        if (!ray_box_local(ol, dl, box.half_extents_m, t, nl)) continue;
        const std::size_t i = index(u, v);
        if (t >= depth_[i]) continue;
        write_pixel(i, static_cast<float>(t), PixelLabel::kRobot, box.T_base_geom.linear() * nl,
                    pixel_ray_base(u, v), kRobotAlbedo);
      }
    }
  }
  for (const SphereShape& s : scene.robot.spheres) {
    std::array<Eigen::Vector3d, 8> corners;
    for (int i = 0; i < 8; ++i) {
      const double r = s.radius_m;
      corners[static_cast<std::size_t>(i)] =
          s.center_base_m + Eigen::Vector3d((i & 1) ? r : -r, (i & 2) ? r : -r, (i & 4) ? r : -r);
    }
    int u0, u1, v0, v1;
    if (!screen_bounds(corners.data(), 8, u0, u1, v0, v1)) continue;
    for (int v = v0; v < v1; ++v) {
      for (int u = u0; u < u1; ++u) {
        const Eigen::Vector3d d = pixel_ray_base(u, v);
        double t0, t1;
        if (!ray_sphere(o, d, s.center_base_m, s.radius_m, t0, t1) || t0 <= 0.0) continue;
        const std::size_t i = index(u, v);
        if (t0 >= depth_[i]) continue;
        const Eigen::Vector3d n = (o + t0 * d - s.center_base_m) / s.radius_m;
        write_pixel(i, static_cast<float>(t0), PixelLabel::kRobot, n, d, kTipAlbedo);
      }
    }
  }
}

void Renderer::sensor_pass(host::RgbdFrame& frame, FrameGroundTruth& truth) {
  const NoiseConfig& nc = camera_.noise;
  const bool noisy = nc.enabled;
  const double unit = camera_.depth_unit_m;
  const float inv_unit = static_cast<float>(1.0 / unit);
  const float min_z = static_cast<float>(camera_.min_depth_m);
  const float max_z = static_cast<float>(camera_.max_depth_m);
  const float a = static_cast<float>(nc.depth_sigma_coeff_per_m);
  const float cos_max = static_cast<float>(std::cos(nc.max_incidence_deg * std::numbers::pi / 180.0));
  const bool incidence_holes = nc.max_incidence_deg < 90.0;
  // Dropout when the top 32 random bits fall below p·2³².
  const auto dropout_threshold =
      static_cast<std::uint64_t>(std::ldexp(std::clamp(nc.dropout_probability, 0.0, 1.0), 32));
  const float color_sigma = static_cast<float>(nc.color_sigma);
  constexpr std::uint64_t kMask = (std::uint64_t{1} << kGaussianBits) - 1;
  const float* g = gaussian_table_.data();

  const std::size_t pixels = depth_.size();
  std::size_t valid = 0;
  std::size_t object = 0;
  std::size_t robot = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    const float z = depth_[i];
    truth.depth_m[i] = std::isfinite(z) ? z : 0.0f;
    truth.label[i] = label_[i];
    object += label_[i] == static_cast<std::uint8_t>(PixelLabel::kObject);
    robot += label_[i] == static_cast<std::uint8_t>(PixelLabel::kRobot);

    std::uint16_t counts = 0;
    float col[3] = {bgr_[3 * i], bgr_[3 * i + 1], bgr_[3 * i + 2]};
    if (noisy) {
      const std::uint64_t r1 = next_random(rng_);
      const std::uint64_t r2 = next_random(rng_);
      const bool hole = (r1 >> 32) < dropout_threshold ||
                        (incidence_holes && cos_incidence_[i] < cos_max);
      const float zn = z + a * z * z * g[r1 & kMask];
      if (!hole && zn >= min_z && zn <= max_z) {
        counts = static_cast<std::uint16_t>(std::min(65535.0f, std::nearbyint(zn * inv_unit)));
      }
      col[0] += color_sigma * g[r2 & kMask];
      col[1] += color_sigma * g[(r2 >> kGaussianBits) & kMask];
      col[2] += color_sigma * g[(r2 >> (2 * kGaussianBits)) & kMask];
    } else if (z >= min_z && z <= max_z) {
      counts = static_cast<std::uint16_t>(std::min(65535.0f, std::nearbyint(z * inv_unit)));
    }
    frame.depth[i] = counts;
    valid += counts != 0;
    for (std::size_t c = 0; c < 3; ++c) {
      frame.bgr[3 * i + c] =
          static_cast<std::uint8_t>(std::clamp(std::nearbyint(col[c]), 0.0f, 255.0f));
    }
  }
  truth.object_pixels = object;
  truth.robot_pixels = robot;
  truth.valid_depth_pixels = valid;
}

bool Renderer::occluded_by_robot(const RobotShapes& robot, const Eigen::Vector3d& p) const {
  // Segment from the optical centre (t = 0) to p (t = 1).
  const Eigen::Vector3d& o = origin_base_m_;
  const Eigen::Vector3d d = p - o;
  constexpr double kBefore = 1.0 - 1e-9;
  for (const CylinderShape& cyl : robot.cylinders) {
    const Eigen::Matrix3d Rt = cyl.T_base_geom.linear().transpose();
    double t;
    Eigen::Vector3d n;
    if (ray_cylinder_local(Rt * (o - cyl.T_base_geom.translation()), Rt * d, cyl.radius_m,
                           cyl.half_length_m, t, n) &&
        t < kBefore) {
      return true;
    }
  }
  for (const BoxShape& box : robot.boxes) {
    const Eigen::Matrix3d Rt = box.T_base_geom.linear().transpose();
    double t;
    Eigen::Vector3d n;
    if (ray_box_local(Rt * (o - box.T_base_geom.translation()), Rt * d, box.half_extents_m, t,
                      n) &&
        t < kBefore) {
      return true;
    }
  }
  for (const SphereShape& s : robot.spheres) {
    double t0, t1;
    if (ray_sphere(o, d, s.center_base_m, s.radius_m, t0, t1) && t1 > 0.0 && t0 < kBefore) {
      return true;
    }
  }
  return false;
}

double Renderer::patch_visible_fraction(const SceneState& scene) const {
  const double R = scene.radius_m;
  const double theta_max = std::min(object_.patch_radius_m / R, 0.5 * std::numbers::pi);
  const double cos_max = std::cos(theta_max);
  const auto n = static_cast<std::size_t>(object_.patch_samples);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const auto& k = camera_.intrinsics;
  std::size_t visible = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // Area-uniform on the cap: cos θ uniform in [cos θ_max, 1], azimuth on a golden spiral.
    const double ct = 1.0 - (1.0 - cos_max) * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
    const double phi = golden * static_cast<double>(i);
    const Eigen::Vector3d w(st * std::cos(phi), st * std::sin(phi), ct);
    const double r = dented_radius_m(scene.dent, R, w.dot(scene.dent.direction_base));
    const Eigen::Vector3d p = center_base_m_ + r * w;
    if (w.dot(origin_base_m_ - p) <= 0.0) continue;  // faces away from the camera
    const Eigen::Vector3d pc = R_base_camera_.transpose() * (p - origin_base_m_);
    if (pc.z() <= kNearM) continue;
    const double u = k.fx * pc.x() / pc.z() + k.cx;
    const double v = k.fy * pc.y() / pc.z() + k.cy;
    if (u < -0.5 || v < -0.5 || u > k.width - 0.5 || v > k.height - 0.5) continue;
    if (occluded_by_robot(scene.robot, p)) continue;
    ++visible;
  }
  return static_cast<double>(visible) / static_cast<double>(n);
}

void Renderer::render(const SceneState& scene, std::uint64_t sequence, host::RgbdFrame& frame,
                      FrameGroundTruth& truth) {
  const std::size_t pixels = depth_.size();
  std::copy(static_depth_.begin(), static_depth_.end(), depth_.begin());
  std::copy(static_cos_incidence_.begin(), static_cos_incidence_.end(), cos_incidence_.begin());
  std::copy(static_bgr_.begin(), static_bgr_.end(), bgr_.begin());
  std::fill(label_.begin(), label_.end(), static_cast<std::uint8_t>(PixelLabel::kBackground));

  cast_balloon(scene);
  cast_robot(scene);

  frame.sequence = sequence;
  frame.capture_time_ns = scene.t_ns;
  frame.camera = model_;
  frame.depth.resize(pixels);
  frame.bgr.resize(3 * pixels);
  truth.sequence = sequence;
  truth.capture_time_ns = scene.t_ns;
  truth.radius_m = scene.radius_m;
  truth.label.resize(pixels);
  truth.depth_m.resize(pixels);
  sensor_pass(frame, truth);
  truth.patch_visible_fraction = patch_visible_fraction(scene);
}

}  // namespace imp::sim
