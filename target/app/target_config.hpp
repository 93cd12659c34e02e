// The imp-target configuration file: every section and its defaults (the member initialisers).
// docs/configuration.md is generated from these bind() functions (imp-target --print-docs).
#pragma once

#include <array>
#include <cstdint>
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

/// Where topology, snapshots and tasks come from: the host over DDS, or (no host) a file or the
/// built-in demo played by a thread of imp-target.
struct InputConfig {
  std::string source = "demo";     ///< dds | demo | files | host_file | none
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

/// The DDS link of source = "dds" (target/dds/target_link.hpp). The Cyclone configuration comes
/// from CYCLONEDDS_URI (imp-target uses the repository's loopback-only file when it is unset).
struct LinkSettings {
  std::string key_file;                 ///< HMAC key (docs/security.md); empty: unauthenticated
  std::int64_t domain = -1;             ///< DDS domain; -1: Cyclone's default
  double status_period_s = 0.02;        ///< ControllerStatus period
  double snapshot_deadline_s = 0.2;     ///< a snapshot gap this long is a missed deadline
  double liveliness_lease_s = 0.5;      ///< a host silent this long is dead
  double max_pipeline_latency_s = 1.0;  ///< publish − capture time above this is rejected
  double max_clock_offset_s = 0.0;      ///< |receive − publish| above this is rejected; 0: off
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
  LinkSettings link;
  LoopbackConfig loopback;
};

void bind(config::Section& s, SphereCapDemo& demo);
void bind(config::Section& s, InputConfig& input);
void bind(config::Section& s, LoopbackConfig& loopback);
void bind(config::Section& s, LinkSettings& link);
/// The whole file: top-level keys and [controller], [realtime], [bus], [task], [input], [link],
/// [loopback].
void bind(config::Section& s, TargetConfig& config);

}  // namespace imp::app
