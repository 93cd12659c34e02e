#include "target/control/planner.hpp"

#include <cmath>
#include <sstream>

namespace imp::control {

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kOutsidePatch:
      return "outside-patch";
    case PlanStatus::kNonFinite:
      return "non-finite";
    case PlanStatus::kNoPatch:
      return "no-patch";
  }
  return "?";
}

namespace {

bool finite2(const geo::Vec2& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

}  // namespace

std::string validate(const Task& task) {
  std::ostringstream err;
  const paths::Path& p = task.path;
  if (p.segment_count == 0) return "task: the path has no segments";
  if (p.segment_count > paths::kMaxSegments) return "task: the path has too many segments";
  double total = 0.0;
  for (std::uint32_t i = 0; i < p.segment_count; ++i) {
    const paths::Segment& s = p.segments[i];
    if (!(s.duration_s > 0.0) || !std::isfinite(s.duration_s)) {
      err << "task: segment " << i << " has a non-positive or non-finite duration " << s.duration_s;
      return err.str();
    }
    const bool finite = finite2(s.a) && finite2(s.b) && std::isfinite(s.radius_m) &&
                        std::isfinite(s.angle0_rad) && std::isfinite(s.sweep_rad) &&
                        std::isfinite(s.offset0_m) && std::isfinite(s.offset1_m);
    if (!finite) {
      err << "task: segment " << i << " holds a NaN or Inf value";
      return err.str();
    }
    if (s.kind == paths::SegmentKind::kArc && !(s.radius_m > 0.0)) {
      err << "task: arc segment " << i << " has a non-positive radius " << s.radius_m;
      return err.str();
    }
    total += s.duration_s;
  }
  if (!(p.duration_s > 0.0) || std::abs(p.duration_s - total) > 1e-6 * std::max(1.0, total)) {
    err << "task: path duration " << p.duration_s << " s differs from the sum of its segments "
        << total << " s";
    return err.str();
  }
  const paths::OffsetProfile& o = task.offset;
  if (!std::isfinite(o.start_m) || !std::isfinite(o.rate_m_per_s) || !std::isfinite(o.delay_s) ||
      !std::isfinite(o.min_m) || !std::isfinite(o.max_m))
    return "task: the offset profile holds a NaN or Inf value";
  if (o.min_m > o.max_m) {
    err << "task: offset profile min " << o.min_m << " m is above max " << o.max_m << " m";
    return err.str();
  }
  if (!std::isfinite(task.spin_rad)) return "task: spin is not finite";
  if (!gains_valid(task.gains)) return "task: a gain is negative or not finite";
  return {};
}

PlanStatus plan(const geo::PatchView& view, const Task& task, double t_s, PlannerState& state,
                Plan& out, const PlanOptions& options) {
  if (view.topology == nullptr || view.index == nullptr || view.state == nullptr ||
      view.dcs_grid == nullptr)
    return PlanStatus::kNoPatch;
  if (!std::isfinite(t_s)) return PlanStatus::kNonFinite;
  const paths::PathSample s = paths::sample(task.path, t_s, state.cursor);
  const double offset = s.offset_m + task.offset.at(t_s);
  if (!finite2(s.point) || !std::isfinite(offset)) return PlanStatus::kNonFinite;

  const geo::Location loc = geo::locate(view.canonical(task.space), s.point, state.hint);
  if (loc.triangle == geo::kNoTriangle) return PlanStatus::kNoPatch;
  const geo::Vec3 n = geo::shaded_normal(view, loc.triangle, loc.bary);
  // The surface's own motion at the point, for the prediction to now (PlanOptions).
  geo::Vec3 surface_motion = geo::Vec3::Zero();
  if (options.vertex_velocity != nullptr) {
    double pressing = 0.0;  // weight of the pressing field
    if (options.vertex_velocity_pressing != nullptr) {
      pressing = options.pressing_blend_m > 0.0
                     ? std::clamp(1.0 - offset / options.pressing_blend_m, 0.0, 1.0)
                     : (offset < 0.0 ? 1.0 : 0.0);
    }
    const geo::Triangle& tri = view.triangle(loc.triangle);
    for (std::size_t i = 0; i < 3; ++i) {
      geo::Vec3 v = options.vertex_velocity[tri[i]];
      if (pressing > 0.0) v += pressing * (options.vertex_velocity_pressing[tri[i]] - v);
      surface_motion += loc.bary[static_cast<Eigen::Index>(i)] * v;
    }
    if (!surface_motion.allFinite()) surface_motion.setZero();
  }
  const geo::Vec3 r = (options.curved_surface
                           ? geo::curved_surface_position(view, loc.triangle, loc.bary)
                           : geo::surface_position(view, loc.triangle, loc.bary)) +
                      options.extrapolate_s * surface_motion;
  const geo::Vec3 tangent = geo::physical_tangent(view, task.space, loc.triangle, task.group);
  const geo::Mat3 R = geo::tool_rotation(n, tangent, task.spin_rad);
  const geo::Vec3 p = r + offset * n;
  if (!p.allFinite() || !R.allFinite()) return PlanStatus::kNonFinite;

  // The path's velocity carried through the same map (see Plan::velocity).
  geo::Vec3 v = geo::Vec3::Zero();
  geo::Vec3 w = geo::Vec3::Zero();
  if (loc.inside) {
    const geo::Vec3 b_rate = geo::barycentric_rate(view, task.space, loc.triangle, s.velocity);
    const geo::Vec3 n_rate = geo::shaded_normal_rate(view, loc.triangle, loc.bary, b_rate);
    const double offset_rate = s.offset_rate_m_per_s + task.offset.rate_at(t_s);
    const geo::Vec3 surface_rate =
        options.curved_surface ? geo::curved_surface_rate(view, loc.triangle, loc.bary, b_rate)
                               : geo::surface_vector(view, loc.triangle, b_rate);
    v = surface_rate + offset_rate * n + offset * n_rate + surface_motion;
    w = n.cross(n_rate);
    if (!v.allFinite() || !w.allFinite()) {
      v.setZero();
      w.setZero();
    }
  }

  state.hint = loc.triangle;
  out.desired.position = p;
  out.desired.rotation = R;
  out.velocity = v;
  out.angular_velocity = w;
  out.canonical = s.point;
  out.surface_point = r;
  out.normal = n;
  out.offset_m = offset;
  out.triangle = loc.triangle;
  out.lookup = loc.path;
  out.path_finished = s.finished;
  return loc.inside ? PlanStatus::kOk : PlanStatus::kOutsidePatch;
}

}  // namespace imp::control
