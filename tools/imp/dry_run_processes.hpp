// `imp dry-run --processes`: the dry run as three processes on one PC over loopback DDS, in
// real time — imp sim (world, camera frames published over DDS, actuators on a CAN Unix
// socket), imp host --source dds --publish (the pipeline), imp-target (the controller, its
// telemetry to CSV) — then the run evaluated from the target's telemetry and the scenario's R(t).
#pragma once

#include <string>

#include "tools/dryrun/task_spec.hpp"

namespace imp::cli {

struct ProcessesRun {
  std::string scenario_file;
  std::string pipeline_file;
  dryrun::TaskSpec task;
  std::string out_dir;
  double seconds = -1.0;   ///< < 0: the scenario's run.duration_s
  std::string imp_target;  ///< empty: next to this imp in the build tree
  bool quiet = false;
  bool json = false;
};

/// Runs and reports; returns the exit code (0: the run completed and was evaluated).
int run_dry_run_processes(const ProcessesRun& run);

}  // namespace imp::cli
