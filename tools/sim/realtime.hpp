// The real-time simulation: the world stepped against the wall clock (CLOCK_MONOTONIC), the
// actuator emulation listening on a Unix socket for the controller process, camera frames
// rendered on a second thread at the camera rate. What `imp sim` runs.
//
// Threads: the calling thread runs the physics and the CAN socket (an event loop that sleeps in
// ppoll() until the next physics step, the next reply due or a frame arriving); a render thread
// takes the newest scene snapshot (a frame still waiting when the next falls due is dropped and
// counted, its sequence number skipped) and hands the frame to the sinks.
// Time: sim time 0 is the instant the run starts (after the controller connected); frames from
// the controller are stamped with the wall time since then, so reply latencies are real.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tools/sim/scenario.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::sim {

struct RealtimeOptions {
  std::string can_socket;   ///< Unix socket path to listen on; empty: no actuators
  double seconds = -1.0;    ///< run length; < 0: the scenario's run.duration_s; 0: until stopped
  std::string log_dir;      ///< empty: no ground-truth log
  std::int64_t frame_images_every = 0;
  bool render = true;
  bool hold = false;                ///< add gravity compensation g(q) to the joint torques
  double connect_timeout_s = -1.0;  ///< < 0: wait for the controller until stopped
  /// Called about once per second of wall time with a one-line progress report.
  std::function<void(const std::string&)> progress;
};

struct RealtimeStats {
  std::uint64_t steps = 0;
  std::uint64_t frames_rendered = 0;
  std::uint64_t frames_dropped = 0;  ///< due while the previous one was still rendering
  std::int64_t max_lag_ns = 0;       ///< worst delay of a physics step behind the wall clock
  std::uint64_t can_rx = 0;          ///< frames received from the controller
  std::uint64_t can_tx = 0;          ///< replies sent
  bool controller_connected = false;
  bool controller_closed = false;  ///< the run ended because the controller disconnected
  bool stopped = false;            ///< the run ended because `stop` was set
  double sim_seconds = 0.0;
};

class RealtimeSimulation {
 public:
  /// Builds the world and renderer and, with a socket path, starts listening on it (so a
  /// controller may connect as soon as this returns). Throws std::runtime_error on failure.
  RealtimeSimulation(const Scenario& scenario, const RealtimeOptions& options);
  ~RealtimeSimulation();
  RealtimeSimulation(const RealtimeSimulation&) = delete;
  RealtimeSimulation& operator=(const RealtimeSimulation&) = delete;

  /// Frame sinks run on the render thread.
  void add_frame_sink(FrameSink& sink);

  /// CLOCK_MONOTONIC at sim time 0 (set when run() starts stepping, before the first frame;
  /// 0 before). A frame captured at sim time t was captured at start_monotonic_ns() + t.
  [[nodiscard]] std::int64_t start_monotonic_ns() const;

  /// Waits for the controller (if a socket is configured), then runs until the run length
  /// elapses, `stop` becomes true, or the controller disconnects.
  RealtimeStats run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace imp::sim
