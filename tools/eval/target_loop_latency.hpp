// The target's own real-time loop measured for `imp latency --loop target`: RealtimeLoop
// (target/control/loop.hpp) around a real Controller::tick(), on the arm's URDF model, with
// emulated MIT actuators (tools/sim/actuators.hpp) answering over an in-process Unix-socket CAN
// bus from a second, normal-priority thread. No topology is sent, so the controller stays in
// WAIT_TOPOLOGY: the tick reads the bus, runs the safety layer and sends frames, but maps no
// patch. The wake-up and compute figures come from the controller's own histograms
// (Controller::wake_histogram(), compute_histogram()).
#pragma once

#include <string>

#include "tools/eval/latency.hpp"

namespace imp::eval {

/// Runs the target loop for options.seconds. `urdf_path` empty: the source tree's
/// target/robot/imp_arm5.urdf. Throws std::runtime_error when the model cannot be parsed or an
/// enforced real-time setting (SCHED_FIFO) cannot be had.
[[nodiscard]] LoopResult run_target_loop(const LatencyOptions& options,
                                         const std::string& urdf_path = {});

}  // namespace imp::eval
