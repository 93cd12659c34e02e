// A task as written in a configuration file ([task]) and its conversion into a control::Task.
//
//   [task]
//   kind = "circle"          # circle | combined | spiral | raster | polyline | hover
//   space = "dcs"            # dcs (geodesic shape, follows the deforming surface) | scs (material)
//   group = "A"              # A: canonical x-axis tangent | B: principal curvature direction
//   center = [0.0, 0.0]      # canonical coordinates [m]
//   radius = 0.025
//   speed = 0.02
//   offset = 0.03            # normal offset of the path [m] (> 0 above the surface)
//   [task.offset_profile]    # added to offset: start + rate·max(0, t − delay), clamped
//   [task.gains]             # the stiffness law's gains while following this task
//
// Configuration time only (allocates, reports errors as text).
#pragma once

#include <string>
#include <vector>

#include "target/control/planner.hpp"

namespace imp::config {
class Section;
}

namespace imp::control {

struct TaskConfig {
  std::string kind = "circle";
  std::string space = "dcs";
  std::string group = "A";
  std::array<double, 2> center_m{0.0, 0.0};
  double radius_m = 0.025;  ///< circle, combined
  double speed_m_s = 0.02;
  double start_angle_rad = 0.0;  ///< circle
  bool clockwise = false;        ///< circle
  double offset_m = 0.03;
  double spin_rad = 0.0;
  std::vector<double> meridians_rad{0.0, 1.0471975511965976, 2.0943951023931953};  ///< combined
  double spiral_r0_m = 0.005;                                                      ///< spiral
  double spiral_r1_m = 0.03;
  double spiral_turns = 3.0;
  /// raster polygon / polyline points as a flat list [u0, v0, u1, v1, …] [m]
  std::vector<double> points_m{-0.02, -0.02, 0.02, -0.02, 0.02, 0.02, -0.02, 0.02};
  double raster_spacing_m = 0.005;
  bool loop = false;  ///< polyline
  paths::OffsetProfile offset_profile;
  StiffnessGains gains;
};

void bind(config::Section& section, TaskConfig& task);
void bind(config::Section& section, paths::OffsetProfile& profile);

/// Builds the task; empty string on success, else the problem naming the key.
[[nodiscard]] std::string build_task(const TaskConfig& config, Task& out);

}  // namespace imp::control
