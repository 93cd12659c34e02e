// The task of an experiment as a file: which path to draw on the surface, in which canonical
// space, at which normal offset (constant or ramped), with which orientation group and gains.
// The defaults are the paper's evaluation task: a circle of geodesic radius 2.5 cm about the
// seed (the pole) in the DCS at +3 cm, one lap every 10 s.
//
// Configuration time only (allocates, throws).
#pragma once

#include <string>
#include <vector>

#include "shared/config/config.hpp"
#include "shared/geometry/mesh_model.hpp"
#include "target/control/planner.hpp"

namespace imp::dryrun {

enum class PathKind { kCircle, kCombined, kSpiral };

struct TaskSpec {
  PathKind kind = PathKind::kCircle;
  geo::Space space = geo::Space::kDcs;
  double radius_m = 0.025;              ///< circle / combined: geodesic radius; spiral: outer
  double lap_time_s = 10.0;             ///< time for one circumference 2πr (sets the speed)
  std::vector<double> meridians_deg{0.0, 60.0, 120.0};  ///< combined: meridian azimuths
  double spiral_turns = 3.0;
  double offset_m = 0.03;               ///< normal offset d (> 0 hover, < 0 press)
  double ramp_rate_m_per_s = 0.0;       ///< offset ramp (Fig. 12: negative)
  double ramp_delay_s = 0.0;
  double ramp_min_m = -0.06;            ///< the ramp stops here
  geo::TangentGroup group = geo::TangentGroup::kAxisAligned;
  control::StiffnessGains gains;

  [[nodiscard]] double speed_m_s() const;
};

void bind(config::Section& s, TaskSpec& t);
[[nodiscard]] TaskSpec load_task_spec(const std::string& file);

/// The controller's task. @throws std::invalid_argument naming the problem.
[[nodiscard]] control::Task build_task(const TaskSpec& spec);

}  // namespace imp::dryrun
