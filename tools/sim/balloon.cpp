#include "tools/sim/balloon.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace imp::sim {

Balloon::Balloon(const ObjectConfig& config)
    : config_(config),
      center_(config.center_base_m[0], config.center_base_m[1], config.center_base_m[2]) {}

double Balloon::radius_m(double t_s) const {
  if (config_.motion == ObjectMotion::kStill) return config_.still_radius_m;
  const double w = 2.0 * std::numbers::pi * config_.frequency_hz;
  return config_.r_min_m +
         (config_.r_max_m - config_.r_min_m) * 0.5 * (1.0 - std::cos(w * t_s + config_.phase_rad));
}

double Balloon::radius_rate_m_s(double t_s) const {
  if (config_.motion == ObjectMotion::kStill) return 0.0;
  const double w = 2.0 * std::numbers::pi * config_.frequency_hz;
  return (config_.r_max_m - config_.r_min_m) * 0.5 * w * std::sin(w * t_s + config_.phase_rad);
}

double Balloon::stiffness_n_per_m(double radius_m) const {
  const ContactConfig& c = config_.contact;
  const double span = config_.r_max_m - config_.r_min_m;
  if (span <= 0.0) return c.stiffness_at_r_min_n_per_m;
  const double s = (radius_m - config_.r_min_m) / span;
  return c.stiffness_at_r_min_n_per_m +
         (c.stiffness_at_r_max_n_per_m - c.stiffness_at_r_min_n_per_m) * s;
}

ContactState Balloon::contact(const Eigen::Vector3d& p_tip_base_m,
                              const Eigen::Vector3d& v_tip_base_m_s, double t_s) const {
  ContactState out;
  const Eigen::Vector3d d = p_tip_base_m - center_;
  const double dist = d.norm();
  if (dist < 1e-12) return out;  // at the centre the normal is undefined: deep inside, no model
  out.normal_base = d / dist;
  if (p_tip_base_m.z() < center_.z()) return out;  // below the table plane: not the dome
  const double radius = radius_m(t_s);
  const double delta = radius + config_.contact.tip_radius_m - dist;
  if (delta <= 0.0) return out;
  const double delta_rate = radius_rate_m_s(t_s) - out.normal_base.dot(v_tip_base_m_s);
  const double f = stiffness_n_per_m(radius) * delta +
                   config_.contact.damping_n_s_per_m2 * delta * delta_rate;
  out.in_contact = true;
  out.penetration_m = delta;
  out.penetration_rate_m_s = delta_rate;
  out.force_n = std::max(0.0, f);
  out.force_base_n = out.force_n * out.normal_base;
  return out;
}

Dent Balloon::dent(const ContactState& contact, double radius_m) const {
  Dent d;
  d.angular_radius_rad = config_.contact.dent_radius_m / radius_m;
  if (!contact.in_contact) return d;
  d.depth_m = std::min(contact.penetration_m, 0.9 * radius_m);
  d.direction_base = contact.normal_base;
  return d;
}

SurfacePoint Balloon::surface_point(const Eigen::Vector3d& direction_base, double t_s,
                                    const Dent& dent) const {
  const double len = direction_base.norm();
  const Eigen::Vector3d w = len > 1e-300 ? Eigen::Vector3d(direction_base / len)
                                         : Eigen::Vector3d::UnitZ();
  const double R = radius_m(t_s);
  const double cos_gamma = std::clamp(w.dot(dent.direction_base), -1.0, 1.0);
  const double r = dented_radius_m(dent, R, cos_gamma);
  SurfacePoint out;
  out.point_base_m = center_ + r * w;
  out.distance_m = r;
  out.normal_base = w;
  if (dent.depth_m <= 0.0) return out;
  const double gamma = std::acos(cos_gamma);
  const double sin_gamma = std::sin(gamma);
  const double x = gamma / dent.angular_radius_rad;
  if (x >= 1.0 || sin_gamma < 1e-12) return out;
  // f(p) = |p − c| − r(γ(p)), r(γ) = R − D·b(γ/γ_w), b(x) = (1 − x²)²:
  //   ∇f = ω − r'(γ)·∇γ,  ∇γ = −(a − cos γ·ω) / (|p − c|·sin γ),  r'(γ) = 4D·x(1 − x²)/γ_w.
  const double dr_dgamma = 4.0 * dent.depth_m * x * (1.0 - x * x) / dent.angular_radius_rad;
  const Eigen::Vector3d grad =
      w + dr_dgamma * (dent.direction_base - cos_gamma * w) / (r * sin_gamma);
  out.normal_base = grad.normalized();
  return out;
}

std::optional<SurfacePoint> Balloon::ray_hit(const Eigen::Vector3d& origin_base_m,
                                             const Eigen::Vector3d& direction_base,
                                             double t_s) const {
  const double R = radius_m(t_s);
  const Eigen::Vector3d oc = origin_base_m - center_;
  const double a = direction_base.squaredNorm();
  if (!(a > 0.0)) return std::nullopt;
  const double b = direction_base.dot(oc);
  const double disc = b * b - a * (oc.squaredNorm() - R * R);
  if (disc < 0.0) return std::nullopt;
  const double sq = std::sqrt(disc);
  for (const double s : {(-b - sq) / a, (-b + sq) / a}) {
    if (s <= 0.0) continue;
    const Eigen::Vector3d p = origin_base_m + s * direction_base;
    if (p.z() < center_.z()) return std::nullopt;  // the nearest sphere point is below the dome
    SurfacePoint out;
    out.point_base_m = p;
    out.normal_base = (p - center_) / R;
    out.distance_m = R;
    return out;
  }
  return std::nullopt;
}

double dented_radius_m(const Dent& dent, double radius_m, double cos_gamma) {
  if (dent.depth_m <= 0.0) return radius_m;
  const double gamma = std::acos(std::clamp(cos_gamma, -1.0, 1.0));
  const double x = gamma / dent.angular_radius_rad;
  if (x >= 1.0) return radius_m;
  const double b = (1.0 - x * x) * (1.0 - x * x);
  return radius_m - dent.depth_m * b;
}

}  // namespace imp::sim
