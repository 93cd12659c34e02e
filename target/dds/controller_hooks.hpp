// Wires a TargetLink to a control::Controller: accepted samples go to the controller's producer
// API (offer_topology / offer_snapshot / set_task, lock-free hand-offs picked up between ticks),
// and the link thread is the controller's telemetry consumer, turning the newest Telemetry into
// ControllerStatus (mode, poses, torques, timing). Nothing here runs on the control thread.
#pragma once

#include <functional>

#include "target/control/controller.hpp"
#include "target/dds/target_link.hpp"

namespace imp::link {

/// Hooks for `controller` (which must outlive the link). `on_telemetry`, when set, also sees
/// every Telemetry record the link drains (for logging), on the link thread.
[[nodiscard]] LinkHooks make_controller_hooks(
    control::Controller& controller,
    std::function<void(const control::Telemetry&)> on_telemetry = {});

/// Copies the controller's part of the status from one Telemetry record.
void fill_status(const control::Telemetry& t, proto::dds::ControllerStatus& s);

}  // namespace imp::link
