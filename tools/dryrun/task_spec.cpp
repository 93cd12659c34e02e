#include "tools/dryrun/task_spec.hpp"

#include <array>
#include <numbers>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "shared/paths/path_builders.hpp"

namespace imp::dryrun {

namespace {
constexpr std::array<std::pair<PathKind, std::string_view>, 3> kKinds{
    {{PathKind::kCircle, "circle"}, {PathKind::kCombined, "combined"},
     {PathKind::kSpiral, "spiral"}}};
constexpr std::array<std::pair<geo::Space, std::string_view>, 2> kSpaces{
    {{geo::Space::kDcs, "dcs"}, {geo::Space::kScs, "scs"}}};
constexpr std::array<std::pair<geo::TangentGroup, std::string_view>, 2> kGroups{
    {{geo::TangentGroup::kAxisAligned, "a"}, {geo::TangentGroup::kPrincipal, "b"}}};
constexpr double kDegToRad = std::numbers::pi / 180.0;
}  // namespace

double TaskSpec::speed_m_s() const { return 2.0 * std::numbers::pi * radius_m / lap_time_s; }

void bind(config::Section& s, TaskSpec& t) {
  s.enumeration("path", t.kind, kKinds,
                "circle: about the seed; combined: circle plus meridians through the seed "
                "(paper Fig. 7); spiral: from the seed outwards");
  s.enumeration("space", t.space, kSpaces,
                "dcs: geodesic distances kept on the deformed surface; scs: material points "
                "tracked (the first frame's map)");
  s.number("radius", t.radius_m, {0.002, 0.05}, "m", "geodesic radius of the path");
  s.number("lap_time", t.lap_time_s, {0.5, 600.0}, "s",
           "time for one circumference 2π·radius: sets the constant speed of every segment");
  s.number_list("meridians", t.meridians_deg, 1, 32, {0.0, 179.999}, "deg",
                "combined: azimuths of the meridians through the seed, from the u axis");
  s.number("spiral_turns", t.spiral_turns, {0.25, 20.0}, "", "spiral: number of turns");
  s.number("offset", t.offset_m, {-0.08, 0.10}, "m",
           "normal offset along the shaded normal: > 0 hovers, < 0 presses");
  s.number("ramp_rate", t.ramp_rate_m_per_s, {-0.1, 0.1}, "m/s",
           "the offset changes at this rate after ramp_delay (Fig. 12: −0.005)");
  s.number("ramp_delay", t.ramp_delay_s, {0.0, 600.0}, "s", "time before the ramp starts");
  s.number("ramp_min", t.ramp_min_m, {-0.1, 0.1}, "m", "the ramp stops at this offset");
  s.enumeration("group", t.group, kGroups,
                "orientation group: a = SCS axis-aligned tangents, b = principal directions");
  s.table("gains", [&](config::Section& g) { control::bind(g, t.gains); },
          "stiffness and damping of the task (desired frame: z along the tool axis)");
}

TaskSpec load_task_spec(const std::string& file) {
  TaskSpec spec;
  config::load_file(file, [&](config::Section& s) {
    s.table("task", [&](config::Section& t) { bind(t, spec); }, "the task");
  });
  return spec;
}

control::Task build_task(const TaskSpec& spec) {
  control::Task task;
  task.space = spec.space;
  task.group = spec.group;
  task.gains = spec.gains;
  const double speed = spec.speed_m_s();
  paths::PathError e = paths::PathError::kOk;
  switch (spec.kind) {
    case PathKind::kCircle:
      e = paths::build_circle({0.0, 0.0}, spec.radius_m, speed, 0.0, false, 0.0, task.path);
      break;
    case PathKind::kCombined: {
      std::vector<double> az;
      for (double d : spec.meridians_deg) az.push_back(d * kDegToRad);
      e = paths::build_combined({0.0, 0.0}, spec.radius_m, az, speed, 0.0, task.path);
      break;
    }
    case PathKind::kSpiral:
      e = paths::build_spiral({0.0, 0.0}, 0.0, spec.radius_m, spec.spiral_turns, speed, 0.0,
                              task.path);
      break;
  }
  if (e != paths::PathError::kOk) {
    throw std::invalid_argument("task: cannot build the path: " + std::string(to_string(e)));
  }
  task.offset.start_m = spec.offset_m;
  task.offset.rate_m_per_s = spec.ramp_rate_m_per_s;
  task.offset.delay_s = spec.ramp_delay_s;
  task.offset.min_m = std::min(spec.ramp_min_m, spec.offset_m);
  task.offset.max_m = std::max(0.10, spec.offset_m);
  if (const std::string why = control::validate(task); !why.empty()) {
    throw std::invalid_argument(why);
  }
  return task;
}

}  // namespace imp::dryrun
