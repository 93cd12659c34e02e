#include "shared/paths/path_builders.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

namespace imp::paths {

std::string_view to_string(PathError e) {
  switch (e) {
    case PathError::kOk: return "ok";
    case PathError::kBadParameter: return "bad path parameter";
    case PathError::kTooManySegments: return "too many path segments";
    case PathError::kNonConvexRegion: return "raster region is not convex";
    case PathError::kEndpointInKeepOut: return "start or goal lies inside a keep-out polygon";
    case PathError::kNoPath: return "no path around the keep-out polygons";
  }
  return "unknown path error";
}

namespace {

constexpr double kPi = std::numbers::pi;

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool positive(double x) { return std::isfinite(x) && x > 0.0; }

void reset(Path& out) {
  out.segment_count = 0;
  out.loop = false;
  out.duration_s = 0.0;
}

PathError push(Path& out, Segment s) {
  if (out.segment_count >= kMaxSegments) return PathError::kTooManySegments;
  if (!(s.duration_s > 0.0)) return PathError::kOk;  // zero-length pieces are dropped
  out.segments[out.segment_count++] = s;
  out.duration_s += s.duration_s;
  return PathError::kOk;
}

PathError push_line(Path& out, Vec2 a, Vec2 b, double speed, double off0, double off1) {
  Segment s;
  s.kind = SegmentKind::kLine;
  s.a = a;
  s.b = b;
  s.duration_s = (b - a).norm() / speed;
  s.offset0_m = off0;
  s.offset1_m = off1;
  return push(out, s);
}

PathError push_arc(Path& out, Vec2 c, double r, double a0, double sweep, double speed,
                   double offset) {
  Segment s;
  s.kind = SegmentKind::kArc;
  s.a = c;
  s.radius_m = r;
  s.angle0_rad = a0;
  s.sweep_rad = sweep;
  s.duration_s = std::abs(sweep) * r / speed;
  s.offset0_m = s.offset1_m = offset;
  return push(out, s);
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

PathError build_circle(Vec2 center, double radius, double speed, double start_angle,
                       bool clockwise, double offset, Path& out) {
  reset(out);
  if (!finite(center) || !positive(radius) || !positive(speed) || !std::isfinite(start_angle) ||
      !std::isfinite(offset)) {
    return PathError::kBadParameter;
  }
  out.loop = true;
  return push_arc(out, center, radius, start_angle, clockwise ? -2 * kPi : 2 * kPi, speed, offset);
}

PathError build_combined(Vec2 center, double radius, std::span<const double> azimuths,
                         double speed, double offset, Path& out) {
  reset(out);
  if (!finite(center) || !positive(radius) || !positive(speed) || azimuths.empty() ||
      !std::isfinite(offset)) {
    return PathError::kBadParameter;
  }
  std::vector<double> az(azimuths.begin(), azimuths.end());
  for (double a : az) {
    if (!std::isfinite(a) || a < 0.0 || a >= kPi) return PathError::kBadParameter;
  }
  std::sort(az.begin(), az.end());
  // The explicit return type matters: `auto` would return an Eigen expression that refers to
  // the temporary Vec2.
  const auto on_circle = [&](double a) -> Vec2 {
    return center + radius * Vec2(std::cos(a), std::sin(a));
  };
  // Meridian i runs from angle s_i through the centre to s_i + π. s_0 = az[0]; after an even i
  // the path stands at az[i] + π and the counter-clockwise arc to az[i+1] + π is shorter than π;
  // after an odd i it stands at az[i] and goes on to az[i+1]. The last arc closes the loop.
  const auto wrap = [](double a) {
    a = std::fmod(a, 2 * kPi);
    return a < 0 ? a + 2 * kPi : a;
  };
  double s = az[0];
  for (std::size_t i = 0; i < az.size(); ++i) {
    const double e = s + kPi;
    if (auto err = push_line(out, on_circle(s), on_circle(e), speed, offset, offset);
        err != PathError::kOk) {
      return err;
    }
    const double target = (i + 1 < az.size()) ? az[i + 1] + (i % 2 == 0 ? kPi : 0.0) : az[0];
    const double sweep = wrap(target - e);
    if (auto err = push_arc(out, center, radius, e, sweep, speed, offset); err != PathError::kOk) {
      return err;
    }
    s = e + sweep;
  }
  out.loop = true;
  return PathError::kOk;
}

PathError build_spiral(Vec2 center, double r0, double r1, double turns, double speed,
                       double offset, Path& out, int segments_per_turn) {
  reset(out);
  if (!finite(center) || !std::isfinite(r0) || !std::isfinite(r1) || r0 < 0 || r1 < 0 ||
      !positive(turns) || !positive(speed) || segments_per_turn < 8 || !std::isfinite(offset)) {
    return PathError::kBadParameter;
  }
  const int n = static_cast<int>(std::ceil(turns * segments_per_turn));
  if (n > static_cast<int>(kMaxSegments)) return PathError::kTooManySegments;
  auto at = [&](int i) -> Vec2 {
    const double u = static_cast<double>(i) / n;
    const double ang = 2 * kPi * turns * u;
    const double r = r0 + u * (r1 - r0);
    return center + r * Vec2(std::cos(ang), std::sin(ang));
  };
  for (int i = 0; i < n; ++i) {
    if (auto e = push_line(out, at(i), at(i + 1), speed, offset, offset); e != PathError::kOk) {
      return e;
    }
  }
  return PathError::kOk;
}

PathError build_raster(std::span<const Vec2> poly, double spacing, double speed, double offset,
                       Path& out) {
  reset(out);
  if (poly.size() < 3 || !positive(spacing) || !positive(speed) || !std::isfinite(offset)) {
    return PathError::kBadParameter;
  }
  for (const Vec2& p : poly) {
    if (!finite(p)) return PathError::kBadParameter;
  }
  // Convexity: every turn has the same sign.
  int sign = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % poly.size()];
    const Vec2& c = poly[(i + 2) % poly.size()];
    const double z = cross(b - a, c - b);
    if (std::abs(z) < 1e-18) continue;
    const int s = z > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    if (s != sign) return PathError::kNonConvexRegion;
  }
  if (sign == 0) return PathError::kBadParameter;
  double y_lo = poly[0].y(), y_hi = poly[0].y();
  for (const Vec2& p : poly) {
    y_lo = std::min(y_lo, p.y());
    y_hi = std::max(y_hi, p.y());
  }
  std::vector<std::pair<Vec2, Vec2>> rows;
  for (double y = y_lo + 0.5 * spacing; y < y_hi; y += spacing) {
    double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2& a = poly[i];
      const Vec2& b = poly[(i + 1) % poly.size()];
      if ((a.y() - y) * (b.y() - y) > 0 || a.y() == b.y()) continue;
      const double x = a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
    }
    if (x_hi > x_lo) rows.push_back({{x_lo, y}, {x_hi, y}});
  }
  if (rows.empty()) return PathError::kBadParameter;
  Vec2 prev = rows[0].first;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    Vec2 a = rows[r].first, b = rows[r].second;
    if (r % 2 == 1) std::swap(a, b);
    if (r > 0) {
      if (auto e = push_line(out, prev, a, speed, offset, offset); e != PathError::kOk) return e;
    }
    if (auto e = push_line(out, a, b, speed, offset, offset); e != PathError::kOk) return e;
    prev = b;
  }
  return PathError::kOk;
}

PathError build_polyline(std::span<const Vec2> points, std::span<const double> speeds,
                         double offset, bool loop, Path& out) {
  reset(out);
  const std::size_t n_seg = loop ? points.size() : points.size() - (points.empty() ? 0 : 1);
  if (points.size() < 2 || speeds.empty() || (speeds.size() != 1 && speeds.size() != n_seg) ||
      !std::isfinite(offset)) {
    return PathError::kBadParameter;
  }
  for (const Vec2& p : points) {
    if (!finite(p)) return PathError::kBadParameter;
  }
  for (double s : speeds) {
    if (!positive(s)) return PathError::kBadParameter;
  }
  for (std::size_t i = 0; i < n_seg; ++i) {
    const double v = speeds.size() == 1 ? speeds[0] : speeds[i];
    if (auto e = push_line(out, points[i], points[(i + 1) % points.size()], v, offset, offset);
        e != PathError::kOk) {
      return e;
    }
  }
  out.loop = loop;
  return PathError::kOk;
}

PathError build_timed_polyline(std::span<const Vec2> points, std::span<const double> times,
                               std::span<const double> offsets, Path& out) {
  reset(out);
  if (points.size() < 2 || times.size() != points.size() || offsets.size() != points.size()) {
    return PathError::kBadParameter;
  }
  if (points.size() - 1 > kMaxSegments) return PathError::kTooManySegments;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i]) || !std::isfinite(times[i]) || !std::isfinite(offsets[i])) {
      return PathError::kBadParameter;
    }
    if (i > 0 && !(times[i] > times[i - 1])) return PathError::kBadParameter;
  }
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    Segment s;
    s.kind = SegmentKind::kLine;
    s.a = points[i];
    s.b = points[i + 1];
    s.duration_s = times[i + 1] - times[i];
    s.offset0_m = offsets[i];
    s.offset1_m = offsets[i + 1];
    if (auto e = push(out, s); e != PathError::kOk) return e;
  }
  return PathError::kOk;
}

bool inside_polygon(std::span<const Vec2> poly, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      if (p.x() < x) in = !in;
    }
  }
  return in;
}

bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const auto orient = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    const double v = cross(q - p, r - p);
    return (v > 0) - (v < 0);
  };
  const auto on_segment = [](const Vec2& p, const Vec2& q, const Vec2& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

PathError plan_around_keepouts(Vec2 start, Vec2 goal, std::span<const Polygon> keepouts,
                               double clearance, std::vector<Vec2>& waypoints) {
  waypoints.clear();
  if (!finite(start) || !finite(goal) || !std::isfinite(clearance) || clearance < 0) {
    return PathError::kBadParameter;
  }
  for (const Polygon& poly : keepouts) {
    if (poly.size() < 3) return PathError::kBadParameter;
    for (const Vec2& p : poly) {
      if (!finite(p)) return PathError::kBadParameter;
    }
    if (inside_polygon(poly, start) || inside_polygon(poly, goal)) {
      return PathError::kEndpointInKeepOut;
    }
  }
  // Nodes: start, goal, and every polygon vertex pushed outward along its corner bisector far
  // enough that both adjacent edges are at least `clearance` (plus a margin) away.
  std::vector<Vec2> nodes{start, goal};
  const double margin = 1e-6 + 1e-3 * clearance;
  for (const Polygon& poly : keepouts) {
    double area2 = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) area2 += cross(poly[i], poly[(i + 1) % poly.size()]);
    const double orientation = area2 > 0 ? 1.0 : -1.0;  // +1: counter-clockwise
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2& prev = poly[(i + poly.size() - 1) % poly.size()];
      const Vec2& p = poly[i];
      const Vec2& next = poly[(i + 1) % poly.size()];
      // Outward normals of the two edges (right of the direction for counter-clockwise).
      const Vec2 d0 = (p - prev).normalized(), d1 = (next - p).normalized();
      const Vec2 n0 = orientation * Vec2(d0.y(), -d0.x());
      const Vec2 n1 = orientation * Vec2(d1.y(), -d1.x());
      Vec2 bis = n0 + n1;
      const double len = bis.norm();
      if (len < 1e-9) continue;  // a spike: no useful corner
      bis /= len;
      const double c = std::max(bis.dot(n0), 0.2);  // cos of half the turn, capped for spikes
      nodes.push_back(p + (clearance + margin) / c * bis);
    }
  }
  const auto blocked = [&](const Vec2& a, const Vec2& b) {
    for (const Polygon& poly : keepouts) {
      for (std::size_t i = 0; i < poly.size(); ++i) {
        if (segments_intersect(a, b, poly[i], poly[(i + 1) % poly.size()])) return true;
      }
      if (inside_polygon(poly, 0.5 * (a + b))) return true;
    }
    return false;
  };
  const std::size_t n = nodes.size();
  for (std::size_t i = 2; i < n; ++i) {  // a pushed-out vertex inside another keep-out is unusable
    for (const Polygon& poly : keepouts) {
      if (inside_polygon(poly, nodes[i])) nodes[i] = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> parent(n, n);
  std::vector<bool> done(n, false);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[0] = 0;
  heap.push({0.0, 0});
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (done[u]) continue;
    done[u] = true;
    if (u == 1) break;
    for (std::size_t v = 0; v < n; ++v) {
      if (done[v] || !finite(nodes[v])) continue;
      const double w = (nodes[v] - nodes[u]).norm();
      if (d + w >= dist[v] || blocked(nodes[u], nodes[v])) continue;
      dist[v] = d + w;
      parent[v] = u;
      heap.push({dist[v], v});
    }
  }
  if (!done[1]) return PathError::kNoPath;
  for (std::size_t v = 1; v != n; v = parent[v]) {
    waypoints.push_back(nodes[v]);
    if (v == 0) break;
  }
  std::reverse(waypoints.begin(), waypoints.end());
  return PathError::kOk;
}

}  // namespace imp::paths
