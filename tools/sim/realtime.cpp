#include "tools/sim/realtime.hpp"

#include <poll.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "target/bus/unix_can_bus.hpp"
#include "tools/sim/gravity_hold.hpp"

namespace imp::sim {
namespace {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

struct RealtimeSimulation::Impl {
  Scenario scenario;
  RealtimeOptions options;
  std::unique_ptr<World> world;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<ActuatorEmulator> actuators;
  std::unique_ptr<GroundTruthLog> log;
  std::unique_ptr<GravityCompensation> hold;
  std::unique_ptr<bus::UnixCanListener> listener;
  std::unique_ptr<bus::UnixCanBus> bus;
  std::vector<FrameSink*> sinks;
  std::atomic<std::int64_t> start_monotonic_ns{0};

  // Render hand-off: the newest scene snapshot.
  std::mutex mutex;
  std::condition_variable cv;
  bool job_ready = false;
  bool quit = false;
  SceneState job;
  std::uint64_t job_sequence = 0;
  std::atomic<std::uint64_t> rendered{0};
  std::uint64_t dropped = 0;

  void render_loop() {
    SceneState scene;
    host::RgbdFrame frame;
    FrameGroundTruth truth;
    for (;;) {
      std::uint64_t seq = 0;
      {
        std::unique_lock<std::mutex> lock(mutex);
        cv.wait(lock, [&] { return job_ready || quit; });
        if (!job_ready) return;
        std::swap(scene, job);
        seq = job_sequence;
        job_ready = false;
      }
      renderer->render(scene, seq, frame, truth);
      if (log) log->log_frame(frame, truth);
      for (FrameSink* s : sinks) s->on_frame(frame, truth);
      rendered.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void post_frame(std::uint64_t seq) {
    std::lock_guard<std::mutex> lock(mutex);
    if (job_ready) ++dropped;  // the previous one never started: replace it
    world->scene_state(job);
    job_sequence = seq;
    job_ready = true;
    cv.notify_one();
  }
};

RealtimeSimulation::RealtimeSimulation(const Scenario& scenario, const RealtimeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.scenario = scenario;
  s.options = options;
  s.world = std::make_unique<World>(scenario);
  s.renderer = std::make_unique<Renderer>(scenario.camera, scenario.object, scenario.scene);
  s.actuators = std::make_unique<ActuatorEmulator>(scenario.actuators,
                                                   static_cast<std::uint64_t>(scenario.run.seed));
  if (options.hold) {
    const auto& g = scenario.physics.gravity_m_s2;
    s.hold = std::make_unique<GravityCompensation>(resolved_urdf_path(scenario.robot),
                                                   Eigen::Vector3d(g[0], g[1], g[2]));
  }
  if (!options.can_socket.empty()) {
    if (s.actuators->joint_count() != s.world->joint_count()) {
      throw std::runtime_error("the scenario configures " +
                               std::to_string(s.actuators->joint_count()) +
                               " actuators but the arm has " +
                               std::to_string(s.world->joint_count()) + " joints");
    }
    auto opened = bus::UnixCanListener::listen(options.can_socket);
    if (!opened.ok()) throw std::runtime_error(opened.error);
    s.listener = std::move(opened.bus);
  }
  if (!options.log_dir.empty()) {
    s.log = std::make_unique<GroundTruthLog>(options.log_dir, scenario, *s.world,
                                             s.renderer->camera_model(),
                                             options.frame_images_every);
  }
}

RealtimeSimulation::~RealtimeSimulation() = default;

void RealtimeSimulation::add_frame_sink(FrameSink& sink) { impl_->sinks.push_back(&sink); }

std::int64_t RealtimeSimulation::start_monotonic_ns() const {
  return impl_->start_monotonic_ns.load();
}

RealtimeStats RealtimeSimulation::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  RealtimeStats stats;

  if (s.listener) {
    const std::int64_t give_up =
        s.options.connect_timeout_s < 0.0
            ? std::numeric_limits<std::int64_t>::max()
            : monotonic_ns() + std::llround(s.options.connect_timeout_s * 1e9);
    while (!stop.load() && monotonic_ns() < give_up) {
      auto accepted = s.listener->accept(100);
      if (accepted.ok()) {
        s.bus = std::move(accepted.bus);
        break;
      }
    }
    if (!s.bus) {
      stats.stopped = stop.load();
      if (!stats.stopped) {
        throw std::runtime_error("no controller connected to '" + s.options.can_socket +
                                 "' within " + std::to_string(s.options.connect_timeout_s) + " s");
      }
      return stats;
    }
    stats.controller_connected = true;
  }

  const std::int64_t t0 = monotonic_ns();
  s.start_monotonic_ns.store(t0);
  std::thread render_thread;
  if (s.options.render) render_thread = std::thread([&s] { s.render_loop(); });

  const double seconds = s.options.seconds < 0.0 ? s.scenario.run.duration_s : s.options.seconds;
  const std::int64_t end_ns = seconds > 0.0 ? std::llround(seconds * 1e9)
                                            : std::numeric_limits<std::int64_t>::max();
  const std::int64_t dt = s.world->timestep_ns();
  const std::size_t n = s.world->joint_count();
  std::vector<double> tau(n, 0.0);
  std::vector<double> g(n, 0.0);
  std::uint64_t next_frame = 0;
  std::int64_t next_frame_ns = 0;
  std::int64_t next_progress_ns = 1'000'000'000;
  bool bus_open = s.bus != nullptr;
  proto::CanFrame frame;
  std::deque<proto::CanFrame> due;

  while (!stop.load() && s.world->now_ns() < end_ns) {
    const std::int64_t now = monotonic_ns() - t0;

    // CAN: frames stamped with the wall time since start, replies sent when due.
    if (bus_open) {
      for (;;) {
        const bus::BusStatus st = s.bus->receive(frame);
        if (st == bus::BusStatus::kOk) {
          ++stats.can_rx;
          s.actuators->on_frame(frame, now, s.world->joint_positions(),
                                s.world->joint_velocities());
        } else if (st == bus::BusStatus::kClosed) {
          bus_open = false;
          break;
        } else if (st != bus::BusStatus::kErrorFrame) {
          break;
        }
      }
      due.clear();
      s.actuators->take_due_replies(now, due);
      for (const proto::CanFrame& f : due) {
        if (s.bus->send(f) == bus::BusStatus::kOk) ++stats.can_tx;
      }
      if (!bus_open) {
        stats.controller_closed = true;
        break;
      }
    }

    // Physics: every step whose end the wall clock has passed.
    while (s.world->now_ns() + dt <= now && s.world->now_ns() < end_ns) {
      const std::int64_t sim_now = s.world->now_ns();
      if (s.options.render && sim_now >= next_frame_ns) {
        s.post_frame(next_frame);
        ++next_frame;
        next_frame_ns = frame_time_ns(next_frame, s.scenario.camera.rate_hz);
      }
      std::fill(tau.begin(), tau.end(), 0.0);
      if (s.bus) {
        s.actuators->joint_torques(s.world->joint_positions(), s.world->joint_velocities(), tau);
      }
      if (s.hold) {
        s.hold->torques(s.world->joint_positions(), g);
        for (std::size_t j = 0; j < n; ++j) tau[j] += g[j];
      }
      s.world->set_joint_torques(tau);
      s.world->step();
      ++stats.steps;
      if (s.log) s.log->log_step(s.world->last_step());
      stats.max_lag_ns = std::max(stats.max_lag_ns, now - (sim_now + dt));
    }

    if (now >= next_progress_ns && s.options.progress) {
      next_progress_ns += 1'000'000'000;
      const ContactState c = s.world->contact_now();
      char line[256];
      std::snprintf(line, sizeof(line),
                    "t=%7.2f s  steps=%llu  frames=%llu (dropped %llu)  lag max %.2f ms  "
                    "can rx=%llu tx=%llu  R=%.4f m  F=%.2f N",
                    s.world->now_s(), static_cast<unsigned long long>(stats.steps),
                    static_cast<unsigned long long>(s.rendered.load()),
                    static_cast<unsigned long long>(s.dropped), 1e-6 * static_cast<double>(stats.max_lag_ns),
                    static_cast<unsigned long long>(stats.can_rx),
                    static_cast<unsigned long long>(stats.can_tx), s.world->object_radius_m(),
                    c.force_n);
      s.options.progress(line);
    }

    // Sleep until the next step ends, the next reply is due, or a frame arrives.
    std::int64_t wake = s.world->now_ns() + dt;
    wake = std::min(wake, s.actuators->next_reply_due_ns());
    const std::int64_t wait = wake - (monotonic_ns() - t0);
    if (wait > 0) {
      timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
      pollfd pfd{bus_open ? s.bus->fd() : -1, POLLIN, 0};
      (void)ppoll(&pfd, bus_open ? 1 : 0, &ts, nullptr);  // EINTR (a signal) just loops
    }
  }

  if (render_thread.joinable()) {
    {
      std::lock_guard<std::mutex> lock(s.mutex);
      s.quit = true;
    }
    s.cv.notify_one();
    render_thread.join();
  }
  if (s.log) s.log->flush();
  stats.frames_rendered = s.rendered.load();
  stats.frames_dropped = s.dropped;
  stats.stopped = stop.load();
  stats.sim_seconds = s.world->now_s();
  return stats;
}

}  // namespace imp::sim
