#include "target/app/target_config.hpp"

#include <array>
#include <span>
#include <string_view>

#include "shared/config/config.hpp"

namespace imp::app {

void bind(config::Section& s, SphereCapDemo& d) {
  s.numbers("center", std::span<double>(d.center_m.data(), 3), {-5.0, 5.0}, "m",
            "sphere centre, base frame");
  s.number("radius", d.radius_m, {0.01, 1.0}, "m", "sphere radius at rest (SCS flattened here)");
  s.number("amplitude", d.amplitude_m, {0.0, 0.1}, "m", "breathing amplitude of the radius");
  s.number("frequency", d.frequency_hz, {0.0, 10.0}, "Hz", "breathing frequency (0: still)");
  s.number("cap_radius", d.cap_radius_m, {0.005, 0.5}, "m", "geodesic radius of the patch");
  s.number("edge", d.edge_m, {0.0005, 0.05}, "m", "triangle edge length in SCS");
  s.integer_as("session", d.session_id, {1, INT64_MAX}, "session id of the demo topology");
  if (s.reading() && d.amplitude_m >= d.radius_m) s.fail("amplitude", "must be below radius");
}

void bind(config::Section& s, InputConfig& in) {
  static constexpr std::array<std::string_view, 5> kSources{"dds", "demo", "files", "host_file",
                                                            "none"};
  s.choice("source", in.source, kSources,
           "dds: the host over DDS ([link]); demo: a built-in breathing sphere cap; files: "
           "topology_file + snapshot_file; "
           "host_file: the file `imp host --out` writes; none: no patch (the controller waits "
           "in WAIT_TOPOLOGY, e.g. for TEACH tests)");
  s.string("host_file", in.host_file,
           "topology + snapshots written by imp host (source = host_file)", true);
  s.string("topology_file", in.topology_file, "text topology file (source = files)", true);
  s.string("snapshot_file", in.snapshot_file,
           "snapshot sequence file, played in a loop with fresh capture times (source = files)",
           true);
  s.number("snapshot_rate", in.snapshot_rate_hz, {0.1, 1000.0}, "Hz", "snapshot playback rate");
  s.table(
      "demo", [&](config::Section& t) { bind(t, in.demo); }, "the built-in demo balloon");
  if (s.reading() && in.source == "files" && (in.topology_file.empty() || in.snapshot_file.empty()))
    s.fail("source", "files needs topology_file and snapshot_file");
  if (s.reading() && in.source == "host_file" && in.host_file.empty())
    s.fail("source", "host_file needs host_file");
}

void bind(config::Section& s, LoopbackConfig& l) {
  s.numbers("tool_position", l.tool_position_m, {-5.0, 5.0}, "m",
            "loopback actuators hold the joints that put the tool here (base frame)");
  s.numbers("tool_axis", l.tool_axis, {-1.0, 1.0}, "", "… with the tool z axis along this");
}

void bind(config::Section& s, LinkSettings& l) {
  s.string("key_file", l.key_file,
           "HMAC-SHA256 key file; when set, tasks and topologies must be signed and fresh and "
           "snapshots bound to the signed session (docs/security.md)",
           true);
  s.integer("domain", l.domain, {-1, 232}, "DDS domain id (-1: Cyclone's default)");
  s.number("status_period", l.status_period_s, {0.001, 10.0}, "s", "ControllerStatus period");
  s.number("snapshot_deadline", l.snapshot_deadline_s, {0.01, 60.0}, "s",
           "a gap between snapshots this long counts as a missed deadline");
  s.number("liveliness_lease", l.liveliness_lease_s, {0.01, 60.0}, "s",
           "a host whose snapshot writer is silent this long is counted as lost");
  s.number("max_pipeline_latency", l.max_pipeline_latency_s, {0.001, 60.0}, "s",
           "snapshots whose publish time is more than this after their capture are rejected");
  s.number("max_clock_offset", l.max_clock_offset_s, {0.0, 60.0}, "s",
           "when host and target share a clock (one PC, PTP): reject snapshots published more "
           "than this before or after they arrive (0: off, separate clocks)");
}

void bind(config::Section& s, TargetConfig& c) {
  s.string("urdf", c.urdf, "robot URDF (empty: the repository's target/robot/imp_arm5.urdf)", true);
  s.string("can", c.can,
           "actuator bus: loopback (in-process fake actuators), unix:PATH (the simulator's "
           "actuator emulation), socketcan:IFACE (real actuators)");
  s.number("seconds", c.seconds, {0.0, 1e7}, "s", "run time (0: until SIGINT/SIGTERM)");
  s.number("status_period", c.status_period_s, {0.0, 3600.0}, "s",
           "period of the status line (0: none)");
  s.table(
      "controller", [&](config::Section& t) { control::bind(t, c.controller); },
      "the controller: rate, modes, safety limits, default gains");
  s.table(
      "realtime", [&](config::Section& t) { control::bind(t, c.realtime); },
      "real-time settings of the control thread");
  s.table(
      "bus", [&](config::Section& t) { bus::bind(t, c.bus); },
      "the actuators on the CAN bus (ids, scalings, limits)");
  s.table(
      "task", [&](config::Section& t) { control::bind(t, c.task); },
      "the task followed until another is set");
  s.table(
      "input", [&](config::Section& t) { bind(t, c.input); },
      "where topology, snapshots and tasks come from");
  s.table(
      "link", [&](config::Section& t) { bind(t, c.link); },
      "the DDS link to the host (input.source = \"dds\")");
  s.table(
      "loopback", [&](config::Section& t) { bind(t, c.loopback); },
      "the in-process actuators of can = \"loopback\"");
  if (s.reading()) {
    const std::string_view can = c.can;
    if (can != "loopback" && can.rfind("unix:", 0) != 0 && can.rfind("socketcan:", 0) != 0)
      s.fail("can", "must be loopback, unix:PATH or socketcan:IFACE");
  }
}

}  // namespace imp::app
