#include "tools/sim/simulation.hpp"

#include <cmath>

namespace imp::sim {

std::int64_t frame_time_ns(std::uint64_t k, double rate_hz) {
  return std::llround(static_cast<double>(k) * 1e9 / rate_hz);
}

Simulation::Simulation(const Scenario& scenario, const SimulationOptions& options)
    : scenario_(scenario), render_(options.render) {
  world_ = std::make_unique<World>(scenario);
  renderer_ = std::make_unique<Renderer>(scenario.camera, scenario.object, scenario.scene);
  actuators_ = std::make_unique<ActuatorEmulator>(scenario.actuators,
                                                  static_cast<std::uint64_t>(scenario.run.seed));
  if (!options.log_dir.empty()) {
    log_ = std::make_unique<GroundTruthLog>(options.log_dir, scenario, *world_,
                                            renderer_->camera_model(), options.frame_images_every);
  }
  tau_.assign(world_->joint_count(), 0.0);
}

Simulation::~Simulation() {
  try {
    if (log_) log_->flush();
  } catch (...) {
    // A destructor cannot report; flush() before destruction to see write failures.
  }
}

void Simulation::attach_actuator_bus(bus::CanBus& bus) {
  if (actuators_->joint_count() != world_->joint_count()) {
    throw std::runtime_error("the scenario configures " +
                             std::to_string(actuators_->joint_count()) +
                             " actuators but the arm has " +
                             std::to_string(world_->joint_count()) + " joints");
  }
  bus_ = &bus;
}

void Simulation::render_frame() {
  world_->render(*renderer_, frames_, frame_, truth_);
  if (log_) log_->log_frame(frame_, truth_);
  for (FrameSink* s : sinks_) s->on_frame(frame_, truth_);
  ++frames_;
  next_frame_ns_ = frame_time_ns(frames_, scenario_.camera.rate_hz);
}

bool Simulation::step() {
  const std::int64_t now = world_->now_ns();
  if (render_ && now >= next_frame_ns_) render_frame();

  std::fill(tau_.begin(), tau_.end(), 0.0);
  if (bus_ != nullptr) {
    if (bus_open_) {
      bus_open_ = service_bus(*bus_, *actuators_, now, world_->joint_positions(),
                              world_->joint_velocities());
    }
    actuators_->joint_torques(world_->joint_positions(), world_->joint_velocities(), tau_);
  }
  if (torque_source_) torque_source_(*world_, tau_);
  world_->set_joint_torques(tau_);
  world_->step();
  if (log_) log_->log_step(world_->last_step());
  return bus_ == nullptr || bus_open_;
}

void Simulation::run_until_ns(std::int64_t t_ns) {
  while (world_->now_ns() < t_ns) {
    if (!step()) break;
  }
}

void Simulation::run() { run_until_ns(std::llround(scenario_.run.duration_s * 1e9)); }

void Simulation::flush() {
  if (log_) log_->flush();
}

}  // namespace imp::sim
