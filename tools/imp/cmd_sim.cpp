// `imp sim`: the simulator as a process of its own — the MuJoCo arm, the breathing balloon, the
// RGB-D camera and the actuator emulation on a Unix-socket CAN bus — in real time against the
// wall clock, or stepped on a virtual clock as fast as the CPU allows.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#if IMP_HAVE_DDS
#include "host/camera/dds_camera.hpp"
#endif
#include "shared/rt/clock.hpp"
#include "shared/rt/recent_samples.hpp"
#include "tools/imp/command.hpp"
#include "tools/sim/gravity_hold.hpp"
#include "tools/sim/realtime.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/simulation.hpp"

namespace imp::cli {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

constexpr const char* kHelp =
    "usage: imp sim --scenario FILE [options]\n"
    "\n"
    "Runs the simulated world: the arm of the scenario's URDF in MuJoCo, the breathing balloon\n"
    "with its contact force, the RGB-D camera and, with --can-socket, the emulated MIT-protocol\n"
    "actuators that a controller process (imp-target) drives over a Unix-socket CAN bus.\n"
    "Real time by default: physics at the scenario's step against the wall clock, camera frames\n"
    "rendered on a second thread at the camera rate. Stops after the run length, on SIGINT or\n"
    "SIGTERM, or when the controller disconnects; prints a progress line every second.\n"
    "\n"
    "options:\n"
    "  --scenario FILE      scenario TOML (tools/scenarios/*.toml; reference: docs/scenarios.md)\n"
    "  --can-socket PATH    listen on this Unix socket for the controller and emulate the\n"
    "                       actuators behind it; the run starts when the controller connects\n"
    "                       (without it the joints get no actuator torque)\n"
    "  --connect-timeout S  give up if no controller connects within S seconds (default: wait)\n"
    "  --seconds N          run length in simulated seconds (default: the scenario's\n"
    "                       run.duration_s; 0: until stopped)\n"
    "  --log DIR            write the ground-truth log to DIR (layout: docs/ground-truth.md)\n"
    "  --frame-images N     with --log: also save every N-th camera frame as PGM/PPM images\n"
    "  --hold               add gravity compensation g(q) to the joint torques (the arm stays\n"
    "                       where it starts when no controller drives it)\n"
    "  --no-render          physics and actuators only, no camera frames\n"
    "  --publish-frames     publish every camera frame over DDS (rt/imp/camera/frame, best\n"
    "                       effort; docs/protocol.md), stamped on this machine's monotonic\n"
    "                       clock, for `imp host --source dds`. Real time only. Cyclone\n"
    "                       configuration: CYCLONEDDS_URI, default the loopback-only file\n"
    "  --stepped            run on a virtual clock as fast as possible (deterministic; no\n"
    "                       socket: with --can-socket it is an error)\n"
    "  --quiet              no progress lines\n"
    "  --print-scenario     print the scenario as TOML (every key) and exit\n"
    "  --print-reference    print the reference of every scenario key (Markdown, as in\n"
    "                       docs/scenarios.md) and exit; needs no --scenario\n"
    "  -h, --help           this text\n";

int run_sim(int argc, char** argv) {
  std::string scenario_file;
  sim::RealtimeOptions rt;
  bool stepped = false;
  bool quiet = false;
  bool print_scenario = false;
  bool publish_frames = false;
  ArgReader args(argc, argv, "imp sim");
  while (args.next()) {
    if (args.help()) {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (args.is("--scenario")) {
      scenario_file = args.value();
    } else if (args.is("--can-socket")) {
      rt.can_socket = args.value();
    } else if (args.is("--connect-timeout")) {
      rt.connect_timeout_s = args.number(0.0, 3600.0);
    } else if (args.is("--seconds")) {
      rt.seconds = args.number(0.0, 1e9);
    } else if (args.is("--log")) {
      rt.log_dir = args.value();
    } else if (args.is("--frame-images")) {
      rt.frame_images_every = args.integer(0, 1000000);
    } else if (args.flag("--hold")) {
      rt.hold = true;
    } else if (args.flag("--no-render")) {
      rt.render = false;
    } else if (args.flag("--publish-frames")) {
      publish_frames = true;
    } else if (args.flag("--stepped")) {
      stepped = true;
    } else if (args.flag("--quiet")) {
      quiet = true;
    } else if (args.flag("--print-scenario")) {
      print_scenario = true;
    } else if (args.flag("--print-reference")) {
      std::fputs(sim::scenario_reference_markdown().c_str(), stdout);
      return 0;
    } else {
      args.unknown();
    }
  }
  if (scenario_file.empty()) throw std::invalid_argument("--scenario FILE is required");
  if (rt.frame_images_every > 0 && rt.log_dir.empty()) {
    throw std::invalid_argument("--frame-images needs --log DIR");
  }
  if (publish_frames && (stepped || !rt.render)) {
    throw std::invalid_argument("--publish-frames needs the real-time mode with rendering");
  }
#if !IMP_HAVE_DDS
  if (publish_frames) {
    throw std::invalid_argument("--publish-frames: this imp was built without DDS");
  }
#endif
  if (stepped && !rt.can_socket.empty()) {
    throw std::invalid_argument("--stepped runs in one process: it cannot serve --can-socket");
  }
  const sim::Scenario scenario = sim::load_scenario(scenario_file);
  if (print_scenario) {
    std::fputs(sim::to_toml(scenario).c_str(), stdout);
    return 0;
  }

  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  if (stepped) {
    sim::SimulationOptions so;
    so.log_dir = rt.log_dir;
    so.render = rt.render;
    so.frame_images_every = rt.frame_images_every;
    sim::Simulation simulation(scenario, so);
    std::unique_ptr<sim::GravityCompensation> hold;
    if (rt.hold) {
      const auto& g = scenario.physics.gravity_m_s2;
      hold = std::make_unique<sim::GravityCompensation>(sim::resolved_urdf_path(scenario.robot),
                                                        Eigen::Vector3d(g[0], g[1], g[2]));
      auto gq = std::make_shared<std::vector<double>>(simulation.world().joint_count());
      simulation.set_torque_source([&hold, gq](const sim::World& w, std::span<double> tau) {
        hold->torques(w.joint_positions(), *gq);
        for (std::size_t j = 0; j < tau.size(); ++j) tau[j] += (*gq)[j];
      });
    }
    const double seconds = rt.seconds < 0.0 ? scenario.run.duration_s : rt.seconds;
    const auto end_ns = static_cast<std::int64_t>(seconds * 1e9);
    std::int64_t next_report = 1'000'000'000;
    while (!g_stop.load() && simulation.now_ns() < end_ns) {
      simulation.run_until_ns(std::min(end_ns, next_report));
      if (!quiet) {
        std::printf("t=%7.2f s  frames=%llu  R=%.4f m  patch visible %.2f\n",
                    1e-9 * static_cast<double>(simulation.now_ns()),
                    static_cast<unsigned long long>(simulation.frames_rendered()),
                    simulation.world().object_radius_m(),
                    simulation.frames_rendered() ? simulation.last_truth().patch_visible_fraction
                                                 : 0.0);
        std::fflush(stdout);
      }
      next_report += 1'000'000'000;
    }
    simulation.flush();
    std::printf("imp sim: %s: %.3f s simulated, %llu frames%s\n", scenario.name.c_str(),
                1e-9 * static_cast<double>(simulation.now_ns()),
                static_cast<unsigned long long>(simulation.frames_rendered()),
                g_stop.load() ? " (stopped by signal)" : "");
    return 0;
  }

  if (!quiet) {
    rt.progress = [](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
  }
  sim::RealtimeSimulation simulation(scenario, rt);
#if IMP_HAVE_DDS
  // Frames out over DDS from the render thread, stamped on the monotonic clock.
  struct Publisher final : sim::FrameSink {
    explicit Publisher(const sim::RealtimeSimulation& s) : simulation(s) {}
    void on_frame(const host::RgbdFrame& frame, const sim::FrameGroundTruth&) override {
      const std::int64_t capture_ns = simulation.start_monotonic_ns() + frame.capture_time_ns;
      (void)camera.publish(frame, capture_ns);
      delay_ms.add(1e-6 * static_cast<double>(rt::monotonic_ns() - capture_ns));
    }
    const sim::RealtimeSimulation& simulation;
    host::CameraPublisher camera;
    /// Of the last 65 536 frames: capture (scene time) → published, rendering included.
    rt::RecentSamples delay_ms;
  };
  std::unique_ptr<Publisher> publisher;
  if (publish_frames) {
    if (std::getenv("CYCLONEDDS_URI") == nullptr) {
      const std::string uri =
          std::string("file://") + IMP_CLI_SOURCE_DIR + "/protocol/dds/cyclonedds-loopback.xml";
      ::setenv("CYCLONEDDS_URI", uri.c_str(), 0);
    }
    publisher = std::make_unique<Publisher>(simulation);
    simulation.add_frame_sink(*publisher);
    std::printf("imp sim: publishing camera frames on rt/imp/camera/frame (CYCLONEDDS_URI %s)\n",
                std::getenv("CYCLONEDDS_URI"));
  }
#endif
  if (!rt.can_socket.empty()) {
    std::printf("imp sim: %s: waiting for the controller on %s\n", scenario.name.c_str(),
                rt.can_socket.c_str());
    std::fflush(stdout);
  }
  const sim::RealtimeStats st = simulation.run(g_stop);
  std::printf(
      "imp sim: %s: %.3f s simulated, %llu steps, %llu frames (%llu dropped), max lag %.2f ms, "
      "can rx %llu tx %llu%s\n",
      scenario.name.c_str(), st.sim_seconds, static_cast<unsigned long long>(st.steps),
      static_cast<unsigned long long>(st.frames_rendered),
      static_cast<unsigned long long>(st.frames_dropped), 1e-6 * static_cast<double>(st.max_lag_ns),
      static_cast<unsigned long long>(st.can_rx), static_cast<unsigned long long>(st.can_tx),
      st.controller_closed ? " (controller disconnected)"
                           : (st.stopped ? " (stopped by signal)" : ""));
  std::printf("imp sim: clock: sim time 0 at monotonic %lld ns\n",
              static_cast<long long>(simulation.start_monotonic_ns()));
#if IMP_HAVE_DDS
  if (publisher) {
    std::printf("imp sim: published %llu camera frames over DDS, %llu failed%s%s\n",
                static_cast<unsigned long long>(publisher->camera.published()),
                static_cast<unsigned long long>(publisher->camera.failed()),
                publisher->camera.failed() > 0 ? ": " : "", publisher->camera.last_error().c_str());
    std::printf("imp sim: capture -> published (rendering and serialising): median %.2f ms, "
                "p99 %.2f ms\n",
                publisher->delay_ms.quantile(0.5), publisher->delay_ms.quantile(0.99));
  }
#endif
  return 0;
}

const Registrar kRegistrar({"sim", "simulated arm, balloon, RGB-D camera and CAN actuators",
                            &run_sim});

}  // namespace
}  // namespace imp::cli
