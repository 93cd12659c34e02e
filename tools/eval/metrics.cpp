#include "tools/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

namespace imp::eval {
namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

Eigen::Vector3d unit_from_spherical(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace

const char* track_name(Track track) {
  switch (track) {
    case Track::kImp:
      return "IMP";
    case Track::kDvp:
      return "DVP";
    case Track::kDvpo:
      return "DVPO";
    case Track::kRobot:
      return "Robot";
  }
  return "?";
}

double wrap_angle(double a) {
  constexpr double kPi = std::numbers::pi;
  a = std::fmod(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  if (a > kPi) a -= 2.0 * kPi;
  return a;
}

Spherical to_spherical(const Eigen::Vector3d& p_m, const Eigen::Vector3d& centre_m) {
  const Eigen::Vector3d d = p_m - centre_m;
  Spherical s;
  s.r = d.norm();
  // atan2 of the horizontal norm keeps θ accurate near the pole (acos(z/r) does not).
  s.theta = std::atan2(std::hypot(d.x(), d.y()), d.z());
  s.phi = std::atan2(d.y(), d.x());
  return s;
}

Rejection ground_truth(const Sample& s, const MetricsOptions& options, GroundTruth& out) {
  if (!std::isfinite(s.t_s) || !std::isfinite(s.radius_m) || !finite(s.centre_m) ||
      !s.uv_m.allFinite() || !std::isfinite(s.offset_m)) {
    return Rejection::kNonFinite;
  }
  if (!(s.radius_m > 0.0)) return Rejection::kBadRadius;
  Spherical target;
  target.r = s.radius_m + s.offset_m;
  if (s.space == Space::kDcs) {
    const double arc = s.uv_m.norm();
    target.theta = arc / s.radius_m;
    target.phi = wrap_angle(std::atan2(s.uv_m.y(), s.uv_m.x()) + options.dcs_azimuth_offset_rad);
  } else {
    if (!s.material_point_m) return Rejection::kMissingMaterialPoint;
    if (!finite(*s.material_point_m)) return Rejection::kNonFinite;
    const Spherical m = to_spherical(*s.material_point_m, s.centre_m);
    if (!(m.r > 0.0)) return Rejection::kBadRadius;
    target.theta = m.theta;
    target.phi = m.phi;
  }
  if (!(target.r > 0.0)) return Rejection::kBadRadius;
  const Eigen::Vector3d outward = unit_from_spherical(target.theta, target.phi);
  out.target = target;
  out.centre_m = s.centre_m;
  out.point_m = s.centre_m + target.r * outward;
  out.inward_normal = -outward;
  out.phi_counted = target.theta >= options.min_theta_for_phi_rad;
  return Rejection::kNone;
}

std::optional<PoseErrors> pose_errors(const ToolPose& pose, const GroundTruth& truth) {
  if (!finite(pose.tip_m) || !finite(pose.axis)) return std::nullopt;
  const double axis_norm = pose.axis.norm();
  if (!(axis_norm > 0.0)) return std::nullopt;
  const Spherical m = to_spherical(pose.tip_m, truth.centre_m);
  PoseErrors e;
  e.r_m = m.r - truth.target.r;
  e.theta_rad = m.theta - truth.target.theta;
  e.phi_rad = wrap_angle(m.phi - truth.target.phi);
  e.phi_counted = truth.phi_counted;
  const double c = std::clamp(pose.axis.dot(truth.inward_normal) / axis_norm, -1.0, 1.0);
  // atan2 of the cross product keeps small angles accurate (acos(c) loses half the digits).
  const double s = pose.axis.cross(truth.inward_normal).norm() / axis_norm;
  e.angle_rad = std::atan2(s, c);
  return e;
}

void StatsAccumulator::add(double e) {
  ++n_;
  const double delta = e - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta * (e - mean_);
  max_abs_ = std::max(max_abs_, std::abs(e));
}

ErrorStats StatsAccumulator::stats() const {
  ErrorStats s;
  s.count = n_;
  if (n_ == 0) return s;
  s.mean = mean_;
  s.max_abs = max_abs_;
  const double var = std::max(0.0, m2_ / static_cast<double>(n_));
  s.std = std::sqrt(var);
  s.rmse = std::sqrt(mean_ * mean_ + var);
  return s;
}

std::vector<SampleErrors> per_sample_errors(std::span<const Sample> samples,
                                            const MetricsOptions& options) {
  std::vector<SampleErrors> out;
  out.reserve(samples.size());
  for (const Sample& s : samples) {
    SampleErrors rec;
    rec.t_s = s.t_s;
    rec.rejection = ground_truth(s, options, rec.truth);
    if (rec.rejection == Rejection::kNone) {
      for (std::size_t k = 0; k < kTrackCount; ++k) {
        if (s.poses[k]) rec.errors[k] = pose_errors(*s.poses[k], rec.truth);
      }
    }
    out.push_back(rec);
  }
  return out;
}

RunMetrics evaluate_run(std::span<const Sample> samples, const MetricsOptions& options) {
  RunMetrics run;
  run.samples = samples.size();
  struct Acc {
    StatsAccumulator r, theta, phi, angle;
  };
  std::array<Acc, kTrackCount> acc;
  for (const Sample& s : samples) {
    GroundTruth truth;
    switch (ground_truth(s, options, truth)) {
      case Rejection::kNone:
        break;
      case Rejection::kNonFinite:
        ++run.rejected_non_finite;
        continue;
      case Rejection::kBadRadius:
        ++run.rejected_bad_radius;
        continue;
      case Rejection::kMissingMaterialPoint:
        ++run.rejected_missing_material_point;
        continue;
    }
    if (!truth.phi_counted) ++run.phi_skipped_near_pole;
    for (std::size_t k = 0; k < kTrackCount; ++k) {
      if (!s.poses[k]) continue;
      const std::optional<PoseErrors> e = pose_errors(*s.poses[k], truth);
      if (!e) {
        ++run.tracks[k].invalid_poses;
        continue;
      }
      acc[k].r.add(e->r_m);
      acc[k].theta.add(e->theta_rad);
      if (e->phi_counted) acc[k].phi.add(e->phi_rad);
      acc[k].angle.add(e->angle_rad);
    }
  }
  for (std::size_t k = 0; k < kTrackCount; ++k) {
    run.tracks[k].r_m = acc[k].r.stats();
    run.tracks[k].theta_rad = acc[k].theta.stats();
    run.tracks[k].phi_rad = acc[k].phi.stats();
    run.tracks[k].angle_rad = acc[k].angle.stats();
  }
  return run;
}

PointTrackingMetrics evaluate_point_tracking(std::span<const Sample> samples, Track track) {
  std::array<StatsAccumulator, 3> acc;
  PointTrackingMetrics out;
  const auto k = static_cast<std::size_t>(track);
  for (const Sample& s : samples) {
    if (s.space != Space::kScs || !s.material_point_m || !s.poses[k]) continue;
    const Eigen::Vector3d& m = *s.material_point_m;
    const Eigen::Vector3d& tip = s.poses[k]->tip_m;
    if (!finite(m) || !finite(tip) || !finite(s.centre_m) || !std::isfinite(s.offset_m)) continue;
    const Eigen::Vector3d radial = m - s.centre_m;
    const double len = radial.norm();
    if (!(len > 0.0)) continue;
    const Eigen::Vector3d e = tip - (m + s.offset_m * radial / len);
    for (int a = 0; a < 3; ++a) acc[static_cast<std::size_t>(a)].add(e[a]);
    ++out.samples;
  }
  for (std::size_t a = 0; a < 3; ++a) out.axis_m[a] = acc[a].stats();
  return out;
}

ForceLine fit_force_line(std::span<const ForceSample> samples) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  ForceLine line;
  for (const ForceSample& f : samples) {
    if (!f.in_contact || !std::isfinite(f.offset_m) || !std::isfinite(f.force_n)) continue;
    const double x = -f.offset_m;
    sx += x;
    sy += f.force_n;
    sxx += x * x;
    sxy += x * f.force_n;
    ++line.count;
  }
  if (line.count == 0) return line;
  const double n = static_cast<double>(line.count);
  const double den = n * sxx - sx * sx;
  if (line.count >= 2 && std::abs(den) > 1e-18) {
    line.slope_n_per_m = (n * sxy - sx * sy) / den;
    line.intercept_n = (sy - line.slope_n_per_m * sx) / n;
  } else {
    line.intercept_n = sy / n;
  }
  return line;
}

ForceBandResult check_force_band(std::span<const ForceSample> still_a,
                                 std::span<const ForceSample> still_b,
                                 std::span<const ForceSample> deforming, double force_limit_n,
                                 double tolerance_n) {
  ForceBandResult r;
  r.still_a = fit_force_line(still_a);
  r.still_b = fit_force_line(still_b);
  // The offset range both still runs cover while in contact.
  double lo = -1e300, hi = 1e300;
  for (auto run : {still_a, still_b}) {
    double run_lo = 1e300, run_hi = -1e300;
    for (const ForceSample& f : run) {
      if (!f.in_contact) continue;
      run_lo = std::min(run_lo, f.offset_m);
      run_hi = std::max(run_hi, f.offset_m);
    }
    lo = std::max(lo, run_lo);
    hi = std::min(hi, run_hi);
  }
  bool made = false;
  for (const ForceSample& f : deforming) {
    if (!std::isfinite(f.force_n)) {
      r.above_limit = true;
      continue;
    }
    r.max_force_n = std::max(r.max_force_n, f.force_n);
    if (f.force_n > force_limit_n) r.above_limit = true;
    if (f.in_contact && !made) {
      made = true;
      r.first_contact_t_s = f.t_s;
    } else if (!f.in_contact && made) {
      if (f.offset_m < 0.0) {
        r.contact_lost_after_made = true;
      } else {
        ++r.approach_breaks;
      }
    }
    if (!f.in_contact || r.still_a.count < 2 || r.still_b.count < 2) continue;
    if (f.offset_m < lo || f.offset_m > hi) continue;
    const double x = -f.offset_m;
    const double fa = r.still_a.slope_n_per_m * x + r.still_a.intercept_n;
    const double fb = r.still_b.slope_n_per_m * x + r.still_b.intercept_n;
    const double band_lo = std::min(fa, fb) - tolerance_n;
    const double band_hi = std::max(fa, fb) + tolerance_n;
    ++r.samples_checked;
    const double excess = f.force_n < band_lo ? band_lo - f.force_n
                          : f.force_n > band_hi ? f.force_n - band_hi
                                                : 0.0;
    if (excess > 0.0) {
      ++r.outside_band;
      r.max_excess_n = std::max(r.max_excess_n, excess);
    }
  }
  return r;
}

}  // namespace imp::eval
