// The imp-target configuration file: every section and its defaults (the member initialisers).
// docs/configuration.md is generated from these bind() functions (imp-target --print-docs).
#pragma once

#include <array>
#include <string>

#include "target/app/patch_files.hpp"
#include "target/bus/joint_bus.hpp"
#include "target/control/controller.hpp"
#include "target/control/loop.hpp"
#include "target/control/task_config.hpp"

namespace imp::config {
class Section;
}

namespace imp::app {

/// Where topology and snapshots come from until the DDS link feeds the controller.
struct InputConfig {
  std::string source = "demo";     ///< demo | files | host_file | none
  std::string topology_file;       ///< files: text topology (patch_files.hpp)
  std::string snapshot_file;       ///< files: snapshot sequence (looped, re-stamped)
  std::string host_file;           ///< host_file: `imp host --out` output (looped, re-stamped)
  double snapshot_rate_hz = 30.0;  ///< playback rate of snapshots
  SphereCapDemo demo;              ///< demo: the breathing balloon
};

/// The in-process actuators of --can loopback: they answer every command and hold still at the
/// joints that put the tool at `tool_position` (IK at start-up).
struct LoopbackConfig {
  std::array<double, 3> tool_position_m{0.26, 0.025, 0.21};
  std::array<double, 3> tool_axis{0.0, 0.0, -1.0};
};

struct TargetConfig {
  std::string urdf;              ///< empty: the repository's target/robot/imp_arm5.urdf
  std::string can = "loopback";  ///< loopback | unix:PATH | socketcan:IFACE
  double seconds = 0.0;          ///< run time; 0: until SIGINT/SIGTERM
  double status_period_s = 1.0;  ///< status line period; 0: none
  control::ControllerConfig controller;
  control::RealtimeConfig realtime;
  bus::JointBusConfig bus;
  control::TaskConfig task;
  InputConfig input;
  LoopbackConfig loopback;
};

void bind(config::Section& s, SphereCapDemo& demo);
void bind(config::Section& s, InputConfig& input);
void bind(config::Section& s, LoopbackConfig& loopback);
/// The whole file: top-level keys and [controller], [realtime], [bus], [task], [input], [loopback].
void bind(config::Section& s, TargetConfig& config);

}  // namespace imp::app
