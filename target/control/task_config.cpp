#include "target/control/task_config.hpp"

#include <array>
#include <span>
#include <string_view>

#include "shared/config/config.hpp"
#include "shared/paths/path_builders.hpp"

namespace imp::control {

namespace {
constexpr std::array<std::string_view, 6> kKinds{"circle", "combined", "spiral",
                                                 "raster", "polyline", "hover"};
constexpr std::array<std::string_view, 2> kSpaces{"dcs", "scs"};
constexpr std::array<std::string_view, 2> kGroups{"A", "B"};
}  // namespace

void bind(config::Section& s, paths::OffsetProfile& p) {
  s.number("start", p.start_m, {-0.5, 0.5}, "m", "offset added at t = 0");
  s.number("rate", p.rate_m_per_s, {-1.0, 1.0}, "m/s", "ramp rate after the delay (0: constant)");
  s.number("delay", p.delay_s, {0.0, 1e6}, "s", "time before the ramp starts");
  s.number("min", p.min_m, {-0.5, 0.5}, "m", "lower clamp of the profile");
  s.number("max", p.max_m, {-0.5, 0.5}, "m", "upper clamp of the profile");
  if (s.reading() && p.min_m > p.max_m) s.fail("min", "must not exceed max");
}

void bind(config::Section& s, TaskConfig& t) {
  s.choice("kind", t.kind, kKinds,
           "path shape: circle, combined (circle + meridians, paper Fig. 7), spiral, raster "
           "(coverage of a convex polygon), polyline, hover (stay over the centre)");
  s.choice("space", t.space, kSpaces,
           "canonical space of the path: dcs (re-flattened every frame: keeps geodesic shape) or "
           "scs (flattened once: follows material points)");
  s.choice("group", t.group, kGroups,
           "reference tangent of the tool frame: A (canonical x-axis) or B (principal curvature "
           "direction at SCS time)");
  s.numbers("center", t.center_m, {-1.0, 1.0}, "m", "centre of circle/combined/spiral/hover");
  s.number("radius", t.radius_m, {1e-4, 1.0}, "m", "circle and combined radius (geodesic)");
  s.number("speed", t.speed_m_s, {1e-4, 1.0}, "m/s", "speed along the path (geodesic)");
  s.number("start_angle", t.start_angle_rad, {-10.0, 10.0}, "rad", "circle: start azimuth");
  s.boolean("clockwise", t.clockwise, "circle: clockwise instead of counter-clockwise");
  s.number("offset", t.offset_m, {-0.2, 0.5}, "m",
           "normal offset of the path (> 0 hover above, < 0 press into the surface)");
  s.number("spin", t.spin_rad, {-10.0, 10.0}, "rad", "tool rotation about its axis");
  s.number_list("meridians", t.meridians_rad, 1, 32, {0.0, 3.1415926535897931}, "rad",
                "combined: azimuths of the meridian segments in [0, π)");
  s.number("spiral_r0", t.spiral_r0_m, {0.0, 1.0}, "m", "spiral: start radius");
  s.number("spiral_r1", t.spiral_r1_m, {0.0, 1.0}, "m", "spiral: end radius");
  s.number("spiral_turns", t.spiral_turns, {0.1, 100.0}, "", "spiral: number of turns");
  s.number_list("points", t.points_m, 4, 2 * 4096, {-1.0, 1.0}, "m",
                "raster polygon or polyline vertices, flat [u0, v0, u1, v1, ...]");
  s.number("raster_spacing", t.raster_spacing_m, {1e-4, 0.1}, "m", "raster: line spacing");
  s.boolean("loop", t.loop, "polyline: close and repeat");
  s.table(
      "offset_profile", [&](config::Section& o) { bind(o, t.offset_profile); },
      "offset profile added to the path's offset (e.g. a press ramp, paper Fig. 12)");
  s.table(
      "gains", [&](config::Section& g) { bind(g, t.gains); },
      "stiffness-law gains used while following the task");
  if (s.reading() && t.points_m.size() % 2 != 0)
    s.fail("points", "needs an even number of values (u, v pairs)");
}

std::string build_task(const TaskConfig& c, Task& out) {
  out = Task{};
  const geo::Vec2 center(c.center_m[0], c.center_m[1]);
  std::vector<geo::Vec2> pts;
  for (std::size_t i = 0; i + 1 < c.points_m.size(); i += 2)
    pts.emplace_back(c.points_m[i], c.points_m[i + 1]);
  paths::PathError e = paths::PathError::kOk;
  if (c.kind == "circle") {
    e = paths::build_circle(center, c.radius_m, c.speed_m_s, c.start_angle_rad, c.clockwise,
                            c.offset_m, out.path);
  } else if (c.kind == "combined") {
    e = paths::build_combined(center, c.radius_m, c.meridians_rad, c.speed_m_s, c.offset_m,
                              out.path);
  } else if (c.kind == "spiral") {
    e = paths::build_spiral(center, c.spiral_r0_m, c.spiral_r1_m, c.spiral_turns, c.speed_m_s,
                            c.offset_m, out.path);
  } else if (c.kind == "raster") {
    e = paths::build_raster(pts, c.raster_spacing_m, c.speed_m_s, c.offset_m, out.path);
  } else if (c.kind == "polyline") {
    const std::array<double, 1> speed{c.speed_m_s};
    e = paths::build_polyline(pts, speed, c.offset_m, c.loop, out.path);
  } else if (c.kind == "hover") {
    out.path.segment_count = 1;
    out.path.duration_s = 1.0;
    out.path.segments[0].a = center;
    out.path.segments[0].b = center;
    out.path.segments[0].duration_s = 1.0;
    out.path.segments[0].offset0_m = out.path.segments[0].offset1_m = c.offset_m;
  } else {
    return "task.kind: unknown kind '" + c.kind + "'";
  }
  if (e != paths::PathError::kOk)
    return "task: cannot build the " + c.kind + " path: " + std::string(paths::to_string(e));
  out.space = c.space == "scs" ? geo::Space::kScs : geo::Space::kDcs;
  out.group = c.group == "B" ? geo::TangentGroup::kPrincipal : geo::TangentGroup::kAxisAligned;
  out.offset = c.offset_profile;
  out.spin_rad = c.spin_rad;
  out.gains = c.gains;
  return validate(out);
}

}  // namespace imp::control
