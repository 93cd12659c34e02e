// The stepped simulation: one process, one thread, a virtual clock. Each step() services the
// actuator emulation (when a bus is attached), applies the joint torques, advances MuJoCo by one
// physics step, logs it, and renders a camera frame whenever one falls due (frame k at
// k / camera.rate_hz, rendered at the first physics step at or after that instant). Nothing reads
// the wall clock, so the same scenario and seeds give bit-identical frames and logs, and a run
// goes as fast as the CPU allows.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/camera/rgbd_frame.hpp"
#include "target/bus/can_bus.hpp"
#include "tools/sim/actuators.hpp"
#include "tools/sim/ground_truth.hpp"
#include "tools/sim/renderer.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/world.hpp"

namespace imp::sim {

/// Receives every rendered camera frame with its ground truth (e.g. a DDS publisher, a host
/// pipeline in the same process, a counter). Called on the simulation's thread.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void on_frame(const host::RgbdFrame& frame, const FrameGroundTruth& truth) = 0;
};

struct SimulationOptions {
  std::string log_dir;                  ///< empty: no ground-truth log
  bool render = true;                   ///< false: no camera frames (physics only)
  std::int64_t frame_images_every = 0;  ///< > 0: the log also keeps every n-th frame as images
};

class Simulation {
 public:
  /// Builds the world and renderer (and the log). Throws on an unusable scenario.
  explicit Simulation(const Scenario& scenario, const SimulationOptions& options = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Torques computed in-process before each step: receives the world and the torques the
  /// actuators produce (zero without a bus) and may change them.
  using TorqueSource = std::function<void(const World& world, std::span<double> tau_nm)>;
  void set_torque_source(TorqueSource source) { torque_source_ = std::move(source); }

  /// Puts the actuator emulation on the far end of `bus` (which must outlive the simulation):
  /// the controller's frames on the other end then drive the joints.
  void attach_actuator_bus(bus::CanBus& bus);
  [[nodiscard]] ActuatorEmulator& actuators() { return *actuators_; }

  void add_frame_sink(FrameSink& sink) { sinks_.push_back(&sink); }

  /// One physics step (and a camera frame first if one is due). Returns false once the
  /// attached bus's peer has closed the connection.
  bool step();
  /// Steps until now_ns() ≥ t_ns.
  void run_until_ns(std::int64_t t_ns);
  /// Steps for the scenario's run.duration_s.
  void run();

  [[nodiscard]] std::int64_t now_ns() const { return world_->now_ns(); }
  [[nodiscard]] World& world() { return *world_; }
  [[nodiscard]] const World& world() const { return *world_; }
  [[nodiscard]] Renderer& renderer() { return *renderer_; }
  [[nodiscard]] std::uint64_t frames_rendered() const { return frames_; }
  [[nodiscard]] const host::RgbdFrame& last_frame() const { return frame_; }
  [[nodiscard]] const FrameGroundTruth& last_truth() const { return truth_; }
  /// Flushes the log (also done by the destructor, which cannot report failures).
  void flush();

 private:
  void render_frame();

  Scenario scenario_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<GroundTruthLog> log_;
  std::unique_ptr<ActuatorEmulator> actuators_;
  bus::CanBus* bus_ = nullptr;
  bool bus_open_ = true;
  TorqueSource torque_source_;
  std::vector<FrameSink*> sinks_;
  bool render_ = true;
  std::uint64_t frames_ = 0;
  std::int64_t next_frame_ns_ = 0;
  host::RgbdFrame frame_;
  FrameGroundTruth truth_;
  std::vector<double> tau_;
};

/// The instant of camera frame k at rate_hz [ns] (exact integer arithmetic for integer rates).
[[nodiscard]] std::int64_t frame_time_ns(std::uint64_t k, double rate_hz);

}  // namespace imp::sim
