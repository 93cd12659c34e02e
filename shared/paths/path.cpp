#include "shared/paths/path.hpp"

#include <algorithm>
#include <cmath>

namespace imp::paths {

Vec2 Segment::start() const {
  if (kind == SegmentKind::kLine) return a;
  return a + radius_m * Vec2(std::cos(angle0_rad), std::sin(angle0_rad));
}

Vec2 Segment::end() const {
  if (kind == SegmentKind::kLine) return b;
  const double e = angle0_rad + sweep_rad;
  return a + radius_m * Vec2(std::cos(e), std::sin(e));
}

double Segment::length_m() const {
  return kind == SegmentKind::kLine ? (b - a).norm() : std::abs(sweep_rad) * radius_m;
}

namespace {

PathSample sample_segment(const Segment& s, double tau_s) {
  PathSample out;
  const double u = std::clamp(tau_s / s.duration_s, 0.0, 1.0);
  out.offset_m = s.offset0_m + u * (s.offset1_m - s.offset0_m);
  out.offset_rate_m_per_s = (s.offset1_m - s.offset0_m) / s.duration_s;
  if (s.kind == SegmentKind::kLine) {
    out.point = s.a + u * (s.b - s.a);
    out.velocity = (s.b - s.a) / s.duration_s;
  } else {
    const double w = s.sweep_rad / s.duration_s;
    const double ang = s.angle0_rad + u * s.sweep_rad;
    const Vec2 radial(std::cos(ang), std::sin(ang));
    out.point = s.a + s.radius_m * radial;
    out.velocity = s.radius_m * w * Vec2(-radial.y(), radial.x());
  }
  return out;
}

}  // namespace

PathSample sample(const Path& path, double t_s, PathCursor& cursor) {
  PathSample out;
  if (path.segment_count == 0 || !(path.duration_s > 0.0)) {
    out.finished = true;
    return out;
  }
  double t = std::isfinite(t_s) ? std::max(0.0, t_s) : 0.0;
  if (t >= path.duration_s) {
    if (!path.loop) {
      const Segment& last = path.segments[path.segment_count - 1];
      out = sample_segment(last, last.duration_s);
      out.velocity = Vec2::Zero();
      out.offset_rate_m_per_s = 0.0;
      out.segment = path.segment_count - 1;
      out.finished = true;
      return out;
    }
    t = std::fmod(t, path.duration_s);
  }
  // Restart the cursor when time went backwards (or a new lap began).
  if (cursor.segment >= path.segment_count || t < cursor.segment_start_s) cursor = {};
  while (cursor.segment + 1 < path.segment_count &&
         t >= cursor.segment_start_s + path.segments[cursor.segment].duration_s) {
    cursor.segment_start_s += path.segments[cursor.segment].duration_s;
    ++cursor.segment;
  }
  out = sample_segment(path.segments[cursor.segment], t - cursor.segment_start_s);
  out.segment = cursor.segment;
  return out;
}

double OffsetProfile::at(double t_s) const {
  const double ramp = rate_m_per_s * std::max(0.0, t_s - delay_s);
  return std::clamp(start_m + ramp, min_m, max_m);
}

double OffsetProfile::rate_at(double t_s) const {
  if (!(t_s > delay_s) || rate_m_per_s == 0.0) return 0.0;
  const double unclamped = start_m + rate_m_per_s * (t_s - delay_s);
  return unclamped > min_m && unclamped < max_m ? rate_m_per_s : 0.0;
}

}  // namespace imp::paths
