#include "tools/eval/target_loop_latency.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

#include "shared/rt/clock.hpp"
#include "shared/rt/histogram.hpp"
#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "target/control/controller.hpp"
#include "target/control/loop.hpp"
#include "target/robot/robot_model.hpp"
#include "tools/sim/actuators.hpp"
#include "tools/sim/scenario.hpp"

#ifndef IMP_EVAL_DEFAULT_URDF
#define IMP_EVAL_DEFAULT_URDF "target/robot/imp_arm5.urdf"
#endif

namespace imp::eval {
namespace {

/// An rt::Histogram [ns] as LatencyStats [µs] (1 µs buckets up to the range, the rest overflow).
LatencyStats from_rt_histogram(const rt::Histogram& h, std::int64_t histogram_max_us) {
  std::vector<std::uint64_t> buckets(static_cast<std::size_t>(histogram_max_us) + 1, 0);
  std::uint64_t overflows = 0;
  for (int i = 0; i < rt::Histogram::kBuckets; ++i) {
    const std::uint64_t c = h.bucket(i);
    if (!c) continue;
    // The bucket's upper edge, as quantile_ns() reports it.
    const std::int64_t us = std::min(rt::Histogram::bucket_upper_ns(i), h.max_ns()) / 1000;
    if (us > histogram_max_us) {
      overflows += c;
    } else {
      buckets[static_cast<std::size_t>(std::max<std::int64_t>(us, 0))] += c;
    }
  }
  LatencyStats s = stats_from_histogram(std::move(buckets), overflows,
                                        static_cast<double>(h.max_ns()) / 1e3,
                                        static_cast<double>(h.min_ns()) / 1e3, h.mean_ns() / 1e3);
  // The controller's histogram knows its quantiles better than the 1 µs re-binning.
  s.p50_us = static_cast<double>(h.quantile_ns(0.5)) / 1e3;
  s.p99_us = static_cast<double>(h.quantile_ns(0.99)) / 1e3;
  s.p999_us = static_cast<double>(h.quantile_ns(0.999)) / 1e3;
  return s;
}

}  // namespace

LoopResult run_target_loop(const LatencyOptions& options, const std::string& urdf_path) {
  const std::string urdf = urdf_path.empty() ? std::string(IMP_EVAL_DEFAULT_URDF) : urdf_path;
  const robot::ParseResult parsed = robot::parse_urdf_file(urdf);
  if (!parsed.model) throw std::runtime_error("target loop: " + parsed.error);
  const robot::RobotModel& model = *parsed.model;

  sim::ActuatorsConfig actuators;
  actuators.count = model.num_joints();
  const bus::JointBusConfig bus_config = actuators.joint_bus_config();
  bus::UnixCanBus::Pair pair = bus::UnixCanBus::make_socket_pair();
  if (!pair.ok()) throw std::runtime_error("target loop: " + pair.error);
  bus::JointBus joints(*pair.a, bus_config);
  sim::ActuatorEmulator emulator(actuators, 1);

  control::ControllerConfig config;
  config.rate_hz = 1e6 / static_cast<double>(options.period_us);
  // The controller holds its snapshot and topology slots inline (megabytes): on the heap.
  auto controller_ptr = std::make_unique<control::Controller>(config, model, joints);
  control::Controller& controller = *controller_ptr;

  // The actuators' side: answers every frame within ~0.2 ms, joints held at zero.
  std::atomic<bool> stop_service{false};
  std::thread service([&] {
    const std::vector<double> q(model.num_joints(), 0.0), qd(model.num_joints(), 0.0);
    const std::int64_t t0 = rt::monotonic_ns();
    while (!stop_service.load(std::memory_order_acquire)) {
      if (!sim::service_bus(*pair.b, emulator, rt::monotonic_ns() - t0, q, qd)) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });

  control::RealtimeConfig rt_config;
  rt_config.sched_fifo = true;
  rt_config.priority = options.priority;
  rt_config.enforce_sched_fifo = true;
  rt_config.lock_memory = true;
  rt_config.cpu = options.cpu;
  rt_config.cpu_latency_us = 0;  // as a deployment holds it (docs/deployment.md), and cyclictest
  rt_config.phase_us = options.loop_phase_us;
  control::RealtimeLoop loop(controller, rt_config);
  // Inside the window when run_latency gives one (cyclictest's run), else from now on.
  const bool windowed = options.window_end_ns > options.window_start_ns;
  if (windowed) rt::sleep_until_ns(options.window_start_ns);
  const std::string error = loop.start();
  if (!error.empty()) {
    stop_service.store(true, std::memory_order_release);
    service.join();
    throw std::runtime_error(error);
  }
  if (windowed) {
    rt::sleep_until_ns(options.window_end_ns);
  } else {
    std::this_thread::sleep_for(std::chrono::duration<double>(options.seconds));
  }
  loop.stop();
  stop_service.store(true, std::memory_order_release);
  service.join();

  LoopResult r;
  r.label = "target loop (target/control RealtimeLoop around Controller::tick, emulated "
            "actuators over a Unix-socket CAN bus, no patch: WAIT_TOPOLOGY)";
  r.wake = from_rt_histogram(controller.wake_histogram(), options.histogram_max_us);
  r.compute = from_rt_histogram(controller.compute_histogram(), options.histogram_max_us);
  r.missed_deadlines = loop.missed_deadlines();
  r.notes = loop.report().notes;
  return r;
}

}  // namespace imp::eval
