#include "target/dds/controller_hooks.hpp"

#include <algorithm>
#include <memory>

namespace imp::link {

void fill_status(const control::Telemetry& t, proto::dds::ControllerStatus& s) {
  s.tick = t.counters.ticks;
  s.mode = static_cast<std::uint8_t>(t.mode);
  s.session_id = t.session_id;
  s.snapshot_sequence = t.snapshot_sequence;
  s.snapshot_age_ns = t.snapshot_age_ns;
  s.active_triangle = t.triangle;
  for (int k = 0; k < 3; ++k) {
    s.desired_position_m[k] = t.desired_position_m[k];
    s.measured_position_m[k] = t.tool_position_m[k];
  }
  // Telemetry quaternions are (w, x, y, z); the status uses ROS's (x, y, z, w).
  for (int k = 0; k < 3; ++k) {
    s.desired_orientation_xyzw[k] = t.desired_quaternion_wxyz[static_cast<std::size_t>(k + 1)];
    s.measured_orientation_xyzw[k] = t.tool_quaternion_wxyz[static_cast<std::size_t>(k + 1)];
  }
  s.desired_orientation_xyzw[3] = t.desired_quaternion_wxyz[0];
  s.measured_orientation_xyzw[3] = t.tool_quaternion_wxyz[0];
  s.contact_force_n = t.contact_force_n;
  s.joint_count = std::min<std::uint32_t>(t.joint_count, proto::kMaxJoints);
  for (std::size_t j = 0; j < proto::kMaxJoints; ++j)
    s.torque_nm[j] = t.tau_nm[j];
  s.tick_compute_ns = t.compute_ns;
}

LinkHooks make_controller_hooks(control::Controller& controller,
                                std::function<void(const control::Telemetry&)> on_telemetry) {
  LinkHooks h;
  h.on_topology = [&controller](const geo::PatchTopology& t) {
    return controller.offer_topology(t) == control::OfferStatus::kOk;
  };
  h.on_snapshot = [&controller](const proto::snapshot::Snapshot& s, const geo::PatchState& st) {
    return controller.offer_snapshot(st, s.header.capture_time_ns, s.header.sequence,
                                     s.header.session_id) == control::OfferStatus::kOk;
  };
  h.on_task = [&controller](const ReceivedTask& r) {
    return controller.set_task(r.task) == control::OfferStatus::kOk;
  };
  // Drain the telemetry ring; keep the newest record and the worst lateness since the last status.
  auto last = std::make_shared<control::Telemetry>();
  // A tick is late when it woke more than one period after its deadline.
  const auto period_ns = static_cast<std::int64_t>(1e9 / controller.config().rate_hz);
  auto late_total = std::make_shared<std::uint64_t>(0);
  h.fill_status = [&controller, last, late_total, period_ns,
                   on_telemetry](proto::dds::ControllerStatus& s) {
    std::int64_t late_max = 0;
    control::Telemetry t;
    while (controller.pop_telemetry(t)) {
      if (on_telemetry) on_telemetry(t);
      late_max = std::max(late_max, t.wake_latency_ns);
      if (t.wake_latency_ns > period_ns) ++*late_total;
      *last = t;
    }
    fill_status(*last, s);
    s.tick_late_max_ns = late_max;
    s.ticks_late = *late_total;
  };
  return h;
}

}  // namespace imp::link
