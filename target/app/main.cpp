// imp-target: the controller as a program. Reads the configuration, opens the actuator bus,
// feeds the controller a topology, snapshots and a task (from the host over DDS, or from files or
// the built-in demo), runs the 200 Hz real-time loop, prints status and tick statistics, and
// shuts down cleanly on SIGINT/SIGTERM (damping frames, then exit-motor-mode).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "shared/config/config.hpp"
#include "shared/rt/clock.hpp"
#include "shared/rt/histogram.hpp"
#include "shared/snapshot/snapshot_codec.hpp"
#if IMP_HAVE_DDS
#include "target/app/dds_input.hpp"
#endif
#include "target/app/loopback_actuators.hpp"
#include "target/app/patch_files.hpp"
#include "target/app/target_config.hpp"
#include "target/bus/socketcan_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "target/control/controller.hpp"
#include "target/control/loop.hpp"
#include "target/robot/robot_model.hpp"

#ifndef IMP_DEFAULT_URDF
#define IMP_DEFAULT_URDF "target/robot/imp_arm5.urdf"
#endif

namespace {

using namespace imp;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) {
  g_stop.store(true);
}

constexpr const char* kHelp =
    R"(imp-target — the imp controller: planner, stiffness law, modes and safety at 200 Hz.

Usage: imp-target [options]

Options:
  --config FILE       TOML configuration (docs/configuration.md lists every key and default).
                      Without it the defaults run: loopback actuators, the demo balloon.
  --can SPEC          actuator bus, overriding the file's `can`:
                        loopback          in-process fake actuators that hold still (no hardware)
                        unix:PATH         connect to a Unix SEQPACKET socket (the simulator's
                                          actuator emulation listens there)
                        socketcan:IFACE   a SocketCAN interface (e.g. socketcan:can0)
  --seconds S         run for S seconds (0: until SIGINT/SIGTERM), overriding the file.
  --write-demo DIR    write DIR/topology.txt and DIR/snapshots.bin (one breathing period of the
                      demo balloon at 30 Hz, as [input.demo] configures it) and exit.
  --telemetry FILE    write every tick's telemetry as CSV (monotonic time, mode, path point,
                      planned Σd, measured tool pose, offset; header in the first line), from
                      the telemetry thread, never the control thread.
  --print-config      print the effective configuration as TOML and exit.
  --print-docs        print the configuration reference (Markdown) and exit.
  --help              this text.

Start-up prints the capacities, the fixed memory footprint and the real-time settings obtained;
a status line follows every status_period seconds; at exit the tick statistics (wake-up latency
and compute time percentiles, missed deadlines, time per mode, safety counters).
Exit codes: 0 ok, 1 runtime failure, 2 bad configuration or options, 3 real-time setting refused.
With [input] source = "dds" the host's topology, snapshots and tasks arrive over DDS ([link]);
the Cyclone configuration is CYCLONEDDS_URI, or the repository's loopback-only file when unset.
)";

struct Options {
  std::string config_file, can, write_demo, telemetry;
  double seconds = -1.0;
  bool print_config = false, print_docs = false;
};

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      std::exit(0);
    } else if (a == "--config") {
      o.config_file = value();
    } else if (a == "--can") {
      o.can = value();
    } else if (a == "--seconds") {
      const std::string v = value();
      char* end = nullptr;
      o.seconds = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(o.seconds >= 0.0) || o.seconds > 1e7)
        throw std::invalid_argument("--seconds: '" + v + "' is not a number in [0, 1e7]");
    } else if (a == "--write-demo") {
      o.write_demo = value();
    } else if (a == "--telemetry") {
      o.telemetry = value();
    } else if (a == "--print-config") {
      o.print_config = true;
    } else if (a == "--print-docs") {
      o.print_docs = true;
    } else {
      throw std::invalid_argument("unknown option '" + a + "' (see --help)");
    }
  }
  return o;
}

std::unique_ptr<bus::CanBus> g_loopback_far_end;

std::unique_ptr<bus::CanBus> open_bus(const app::TargetConfig& c) {
  if (c.can == "loopback") {
    auto pair = bus::UnixCanBus::make_socket_pair();
    if (!pair.ok()) throw std::runtime_error("loopback bus: " + pair.error);
    g_loopback_far_end = std::move(pair.b);
    return std::move(pair.a);
  }
  if (c.can.rfind("unix:", 0) == 0) {
    auto r = bus::UnixCanBus::connect(c.can.substr(5));
    if (!r.ok()) throw std::runtime_error(r.error);
    return std::move(r.bus);
  }
  const std::vector<std::uint32_t> ids = bus::reply_can_ids(c.bus);
  auto r = bus::SocketCanBus::open(c.can.substr(std::strlen("socketcan:")), ids);
  if (!r.ok()) throw std::runtime_error(r.error);
  return std::move(r.bus);
}

/// The snapshot player: the thread a DDS reader will replace.
class SnapshotPlayer {
 public:
  SnapshotPlayer(control::Controller& c, const app::InputConfig& in) : controller_(c), in_(in) {}
  ~SnapshotPlayer() { stop(); }

  void load() {
    if (in_.source == "none") return;
    topology_ = std::make_unique<geo::PatchTopology>();
    if (in_.source == "demo") {
      if (const std::string e = app::make_demo_topology(in_.demo, *topology_); !e.empty())
        throw std::runtime_error(e);
      state_ = std::make_unique<geo::PatchState>();
    } else if (in_.source == "host_file") {
      if (std::string e = app::read_host_snapshot_file(in_.host_file, *topology_, sequence_);
          !e.empty())
        throw std::runtime_error(e);
      wire_ = std::make_unique<snapshot::Snapshot>();
    } else {
      if (std::string e = app::read_topology_file(in_.topology_file, *topology_); !e.empty())
        throw std::runtime_error(e);
      if (std::string e = app::read_snapshot_sequence(in_.snapshot_file, sequence_); !e.empty())
        throw std::runtime_error(e);
      wire_ = std::make_unique<snapshot::Snapshot>();
    }
    std::string error;
    if (controller_.offer_topology(*topology_, &error) != control::OfferStatus::kOk)
      throw std::runtime_error(in_.source + " topology: " + error);
  }
  [[nodiscard]] std::uint32_t triangles() const {
    return topology_ ? topology_->triangle_count : 0;
  }
  [[nodiscard]] std::uint32_t vertices() const { return topology_ ? topology_->vertex_count : 0; }

  void start() {
    if (!topology_) return;
    thread_ = std::thread([this] { run(); });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] std::uint64_t offered() const { return offered_.load(); }
  [[nodiscard]] std::uint64_t rejected() const { return rejected_.load(); }

 private:
  void run() {
    const std::int64_t period = rt::s_to_ns(1.0 / in_.snapshot_rate_hz);
    const std::int64_t t0 = rt::monotonic_ns();
    std::int64_t next = t0;
    std::uint64_t seq = 0;
    while (!stop_.load()) {
      rt::sleep_until_ns(next);
      const std::int64_t now = rt::monotonic_ns();
      control::OfferStatus st;
      if (state_) {
        app::make_demo_state(in_.demo, *topology_, rt::ns_to_s(now - t0), *state_);
        st = controller_.offer_snapshot(*state_, now, ++seq, topology_->session_id);
      } else {
        const app::WireSnapshot& bytes = sequence_[seq++ % sequence_.size()];
        st = snapshot::from_bytes(bytes, *wire_) == snapshot::CodecStatus::kOk
                 ? control::OfferStatus::kOk
                 : control::OfferStatus::kInvalid;
        if (st == control::OfferStatus::kOk) {
          wire_->header.capture_time_ns = now;  // re-stamped: the recording's clock is not ours
          wire_->header.sequence = seq;
          st = controller_.offer_snapshot(*wire_);
        }
      }
      (st == control::OfferStatus::kOk ? offered_ : rejected_).fetch_add(1);
      next += period;
    }
  }

  control::Controller& controller_;
  app::InputConfig in_;
  std::unique_ptr<geo::PatchTopology> topology_;
  std::unique_ptr<geo::PatchState> state_;
  std::unique_ptr<snapshot::Snapshot> wire_;
  std::vector<app::WireSnapshot> sequence_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> offered_{0}, rejected_{0};
};

double us(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-3;
}

/// Capture → first-use latencies in fixed 0.1 ms bins up to 1 s (beyond: the last bin), so a
/// target that runs for days keeps a constant footprint; the maximum is kept exactly.
class CaptureToUse {
 public:
  static constexpr std::int64_t kBinNs = 100'000;
  static constexpr std::size_t kBins = 10'001;

  void record(std::int64_t ns) {
    const auto bin = static_cast<std::size_t>(std::max<std::int64_t>(ns, 0) / kBinNs);
    ++bins_[std::min(bin, kBins - 1)];
    ++count_;
    max_ns_ = std::max(max_ns_, ns);
  }

  /// Nearest-rank percentiles as bin upper edges (to 0.1 ms; "≥ 1000 ms" in the last bin).
  void print() const {
    if (count_ == 0) {
      std::printf("  capture→use      no snapshot used\n");
      return;
    }
    const auto q = [&](double p) {
      const auto rank = std::max<std::uint64_t>(
          1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
      std::uint64_t seen = 0;
      for (std::size_t b = 0; b < kBins; ++b) {
        seen += bins_[b];
        if (seen >= rank) return static_cast<double>((b + 1) * kBinNs) * 1e-6;
      }
      return static_cast<double>(kBins * kBinNs) * 1e-6;
    };
    std::printf(
        "  capture→use      n=%llu  p50=%.1f ms  p99=%.1f ms  max=%.2f ms (snapshot age at "
        "its first tick)\n",
        static_cast<unsigned long long>(count_), q(0.5), q(0.99),
        static_cast<double>(max_ns_) * 1e-6);
  }

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

/// Tick statistics built from the telemetry records, by whichever thread drains them (this
/// program's main loop, or the DDS link thread); read by the main loop for its status lines.
struct TickStats {
  mutable std::mutex mutex;
  rt::Histogram wake, compute;
  /// Capture time → the first tick that used the snapshot (its age then). Meaningful when host
  /// and target share a clock: one PC, or PTP-synchronised.
  CaptureToUse capture_to_use;
  std::array<std::uint64_t, 6> mode_ticks{};
  control::Telemetry last;
  std::uint64_t records = 0;
  std::FILE* csv = nullptr;  ///< --telemetry: one line per record

  static constexpr const char* kCsvHeader =
      "t_ns,mode,blending,path_finished,path_time_s,u_m,v_m,planned_x,planned_y,planned_z,"
      "desired_qw,desired_qx,desired_qy,desired_qz,tool_x,tool_y,tool_z,tool_qw,tool_qx,"
      "tool_qy,tool_qz,offset_m,snapshot_age_ns,contact_force_n,snapshot_sequence,wake_latency_ns,"
      "compute_ns\n";

  void add(const control::Telemetry& t) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (csv != nullptr) write_csv(t);
    if (t.snapshot_sequence != last.snapshot_sequence && t.snapshot_sequence != 0 &&
        t.snapshot_age_ns >= 0)
      capture_to_use.record(t.snapshot_age_ns);
    if (t.wake_latency_ns >= 0) wake.record(t.wake_latency_ns);
    compute.record(t.compute_ns);
    ++mode_ticks[static_cast<std::size_t>(t.mode)];
    ++records;
    last = t;
  }

  void write_csv(const control::Telemetry& t) const {
    const auto& dq = t.desired_quaternion_wxyz;
    const auto& tq = t.tool_quaternion_wxyz;
    std::fprintf(csv,
                 "%lld,%s,%d,%d,%.6f,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,"
                 "%.7g,%.7g,%.7g,%.7g,%.7g,%lld,%.4g,%llu,%lld,%lld\n",
                 static_cast<long long>(t.now_ns), std::string(control::to_string(t.mode)).c_str(),
                 t.blending ? 1 : 0, t.path_finished ? 1 : 0, t.path_time_s, t.canonical.x(),
                 t.canonical.y(), t.planned_position_m.x(), t.planned_position_m.y(),
                 t.planned_position_m.z(), dq[0], dq[1], dq[2], dq[3], t.tool_position_m.x(),
                 t.tool_position_m.y(), t.tool_position_m.z(), tq[0], tq[1], tq[2], tq[3],
                 t.offset_m, static_cast<long long>(t.snapshot_age_ns), t.contact_force_n,
                 static_cast<unsigned long long>(t.snapshot_sequence),
                 static_cast<long long>(t.wake_latency_ns), static_cast<long long>(t.compute_ns));
  }
};

void print_hist(const char* name, const rt::Histogram& h) {
  std::printf("  %-16s n=%llu  p50=%.1f us  p99=%.1f us  p99.9=%.1f us  max=%.1f us\n", name,
              static_cast<unsigned long long>(h.count()), us(h.quantile_ns(0.5)),
              us(h.quantile_ns(0.99)), us(h.quantile_ns(0.999)), us(h.max_ns()));
}

int run(const Options& opt) {
  app::TargetConfig cfg;
  const config::Body body = [&](config::Section& s) { app::bind(s, cfg); };
  if (opt.print_docs) {
    std::fputs(config::to_markdown(body).c_str(), stdout);
    return 0;
  }
  if (!opt.config_file.empty()) config::load_file(opt.config_file, body);
  if (!opt.can.empty()) {
    cfg.can = opt.can;
    if (cfg.can != "loopback" && cfg.can.rfind("unix:", 0) != 0 &&
        cfg.can.rfind("socketcan:", 0) != 0)
      throw std::invalid_argument("--can: '" + cfg.can +
                                  "' is not loopback, unix:PATH or socketcan:IFACE");
  }
  if (opt.seconds >= 0.0) cfg.seconds = opt.seconds;
  if (cfg.urdf.empty()) cfg.urdf = IMP_DEFAULT_URDF;
  if (opt.print_config) {
    std::fputs(config::to_toml(body).c_str(), stdout);
    return 0;
  }
  if (!opt.write_demo.empty()) {
    if (const std::string e = app::write_demo_files(cfg.input.demo, opt.write_demo, 30.0);
        !e.empty())
      throw std::runtime_error(e);
    std::printf("wrote %s/topology.txt and %s/snapshots.bin\n", opt.write_demo.c_str(),
                opt.write_demo.c_str());
    return 0;
  }
  if (const std::string e = bus::validate(cfg.bus); !e.empty())
    throw std::invalid_argument("[bus]: " + e);
  if (const std::string e = control::validate(cfg.controller); !e.empty())
    throw std::invalid_argument(e);

  const robot::ParseResult parsed = robot::parse_urdf_file(cfg.urdf);
  if (!parsed.model) throw std::invalid_argument(parsed.error);
  const robot::RobotModel& model = *parsed.model;
  if (model.num_joints() != cfg.bus.joint_count)
    throw std::invalid_argument("[bus]: " + std::to_string(cfg.bus.joint_count) +
                                " actuators but the URDF " + cfg.urdf + " has " +
                                std::to_string(model.num_joints()) + " joints");

  std::unique_ptr<bus::CanBus> can = open_bus(cfg);
  bus::JointBus joints(*can, cfg.bus);
  std::unique_ptr<app::LoopbackActuators> loopback;
  if (g_loopback_far_end) {
    robot::RobotWorkspace ws(model);
    robot::JointVector seed =
        robot::JointVector::Zero(static_cast<Eigen::Index>(model.num_joints()));
    if (seed.size() >= 4) seed.segment(1, 3) << 0.3, 0.6, 0.6;
    const auto& l = cfg.loopback;
    const robot::IkResult ik = robot::solve_tool_ik(
        model, {l.tool_position_m[0], l.tool_position_m[1], l.tool_position_m[2]},
        {l.tool_axis[0], l.tool_axis[1], l.tool_axis[2]}, seed, ws);
    if (!ik.converged)
      throw std::invalid_argument("[loopback] tool_position is not reachable (IK residual " +
                                  std::to_string(ik.residual) + ")");
    std::array<double, proto::kMaxJoints> q{};
    for (Eigen::Index j = 0; j < ik.q_rad.size(); ++j)
      q[static_cast<std::size_t>(j)] = ik.q_rad[j];
    loopback = std::make_unique<app::LoopbackActuators>(*g_loopback_far_end, cfg.bus, q);
    loopback->start();
  }

  auto controller = std::make_unique<control::Controller>(cfg.controller, model, joints);
  control::Task task;
  if (const std::string e = control::build_task(cfg.task, task); !e.empty())
    throw std::invalid_argument(e);
  std::string error;
  if (controller->set_task(task, &error) != control::OfferStatus::kOk)
    throw std::invalid_argument(error);
  TickStats stats;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> telemetry_file(nullptr, &std::fclose);
  if (!opt.telemetry.empty()) {
    telemetry_file.reset(std::fopen(opt.telemetry.c_str(), "w"));
    if (!telemetry_file) {
      throw std::runtime_error("--telemetry: cannot write '" + opt.telemetry +
                               "': " + std::strerror(errno));
    }
    std::fputs(TickStats::kCsvHeader, telemetry_file.get());
    stats.csv = telemetry_file.get();
  }
  SnapshotPlayer player(*controller, cfg.input);
#if IMP_HAVE_DDS
  std::unique_ptr<app::DdsInput> dds;
  if (cfg.input.source == "dds") {
    if (!std::getenv("CYCLONEDDS_URI"))
      ::setenv("CYCLONEDDS_URI", app::default_dds_config_uri().c_str(), 0);
    dds = std::make_unique<app::DdsInput>(*controller, cfg.link,
                                          [&stats](const control::Telemetry& t) { stats.add(t); });
  } else {
    player.load();
  }
#else
  if (cfg.input.source == "dds")
    throw std::invalid_argument("[input] source = \"dds\": this imp-target was built without DDS");
  player.load();
#endif

  const control::Footprint fp = controller->footprint();
  std::printf("imp-target: %s, %zu joints, bus %s, %.0f Hz\n", cfg.urdf.c_str(), model.num_joints(),
              can->name(), cfg.controller.rate_hz);
  std::printf(
      "capacities: %zu patch vertices, %zu triangles, %zu path segments, %zu joints, "
      "telemetry ring %zu ticks, teach buffer %zu samples\n",
      proto::kMaxPatchVertices, proto::kMaxPatchTriangles, proto::kMaxPathSegments,
      proto::kMaxJoints, control::kTelemetryCapacity, control::kMaxTeachSamples);
  std::printf(
      "fixed memory footprint: %zu bytes (controller %zu, topology slots %zu, snapshot "
      "slots %zu, task slots %zu)\n",
      fp.total(), fp.controller_bytes, fp.topology_bytes, fp.snapshot_bytes, fp.task_bytes);
  if (cfg.input.source == "dds") {
    std::printf("input: dds (CYCLONEDDS_URI %s%s), task until the host sends one: %s in %s\n",
                std::getenv("CYCLONEDDS_URI"),
                cfg.link.key_file.empty() ? ", unauthenticated" : ", authenticated",
                cfg.task.kind.c_str(), cfg.task.space.c_str());
  } else {
    std::printf("input: %s (%u vertices, %u triangles), task: %s in %s, %.1f s\n",
                cfg.input.source.c_str(), player.vertices(), player.triangles(),
                cfg.task.kind.c_str(), cfg.task.space.c_str(), task.path.duration_s);
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  control::RealtimeLoop loop(*controller, cfg.realtime);
  if (const std::string e = loop.start(); !e.empty()) {
    std::fprintf(stderr, "imp-target: %s\n", e.c_str());
    if (loopback) loopback->stop();
    return 3;
  }
  const control::RealtimeReport& rr = loop.report();
  std::printf(
      "real-time: SCHED_FIFO %s (priority %d), memory %s, stack prefaulted %lld bytes, "
      "cpu %d, CPU latency request %s%s%s\n",
      rr.sched_fifo ? "on" : "off", rr.priority, rr.memory_locked ? "locked" : "not locked",
      static_cast<long long>(rr.stack_prefaulted_bytes), rr.cpu,
      rr.cpu_latency_us < 0 ? "none" : (std::to_string(rr.cpu_latency_us) + " µs").c_str(),
      rr.notes.empty() ? "" : "; not obtained: ", rr.notes.c_str());
  std::fflush(stdout);
  player.start();
#if IMP_HAVE_DDS
  if (dds) dds->start();
  const bool link_drains_telemetry = dds != nullptr;
#else
  const bool link_drains_telemetry = false;
#endif

  // The telemetry consumer is this loop, or the link thread when there is one.
  control::Telemetry t;
  const std::int64_t start = rt::monotonic_ns();
  std::int64_t next_status = start + rt::s_to_ns(cfg.status_period_s);
  while (!g_stop.load() && loop.running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!link_drains_telemetry) {
      while (controller->pop_telemetry(t))
        stats.add(t);
    }
    const std::int64_t now = rt::monotonic_ns();
    if (cfg.status_period_s > 0 && now >= next_status) {
      const std::lock_guard<std::mutex> lock(stats.mutex);
      const control::Telemetry& last = stats.last;
      std::printf(
          "t=%6.1f s  %-13s age %6.1f ms  tri %5d  Σd (%.4f, %.4f, %.4f)  tool (%.4f, "
          "%.4f, %.4f)  F %.2f N  wake p99 %.1f us  compute p99 %.1f us\n",
          rt::ns_to_s(now - start), std::string(control::to_string(last.mode)).c_str(),
          us(last.snapshot_age_ns) * 1e-3, last.triangle, last.desired_position_m.x(),
          last.desired_position_m.y(), last.desired_position_m.z(), last.tool_position_m.x(),
          last.tool_position_m.y(), last.tool_position_m.z(), last.contact_force_n,
          us(stats.wake.quantile_ns(0.99)), us(stats.compute.quantile_ns(0.99)));
      std::fflush(stdout);
      next_status += rt::s_to_ns(cfg.status_period_s);
    }
    if (cfg.seconds > 0 && now - start >= rt::s_to_ns(cfg.seconds)) break;
  }
  player.stop();
#if IMP_HAVE_DDS
  if (dds) dds->stop();
#endif
  loop.stop();  // the control thread sends the damping frames and exit-motor-mode
  while (controller->pop_telemetry(t))
    stats.add(t);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the loopback read the exits
  if (loopback) loopback->stop();

  const control::TickCounters& k = controller->counters();
  const control::ProducerCounters pc = controller->producer_counters();
  std::printf("\nimp-target: %s after %.2f s\n", g_stop.load() ? "stopped by signal" : "finished",
              rt::ns_to_s(rt::monotonic_ns() - start));
  std::printf("ticks %llu (telemetry %llu, dropped %zu), missed deadlines %llu\n",
              static_cast<unsigned long long>(loop.ticks()),
              static_cast<unsigned long long>(stats.records), controller->telemetry_dropped(),
              static_cast<unsigned long long>(loop.missed_deadlines()));
  print_hist("wake-up latency", stats.wake);
  print_hist("compute", stats.compute);
  stats.capture_to_use.print();
  std::printf("  modes:");
  const auto& mode_ticks = stats.mode_ticks;
  for (std::size_t m = 0; m < mode_ticks.size(); ++m)
    std::printf(" %s=%llu", std::string(control::to_string(static_cast<control::Mode>(m))).c_str(),
                static_cast<unsigned long long>(mode_ticks[m]));
  std::printf("\n  snapshots offered %llu, rejected %llu, used %llu; fault %s\n",
              static_cast<unsigned long long>(pc.snapshots_accepted),
              static_cast<unsigned long long>(pc.snapshots_rejected + pc.snapshots_wrong_session),
              static_cast<unsigned long long>(k.snapshots_used),
              std::string(control::to_string(controller->fault_cause())).c_str());
  std::printf(
      "  limits: workspace %llu, step %llu, contact force %llu, torque %llu, torque rate "
      "%llu; planner outside %llu, failures %llu; bus send failures %llu\n",
      static_cast<unsigned long long>(k.workspace_clamps),
      static_cast<unsigned long long>(k.step_limits),
      static_cast<unsigned long long>(k.contact_force_limits),
      static_cast<unsigned long long>(k.torque_limits),
      static_cast<unsigned long long>(k.torque_rate_limits),
      static_cast<unsigned long long>(k.planner_outside),
      static_cast<unsigned long long>(k.planner_failures),
      static_cast<unsigned long long>(k.bus_send_failures));
#if IMP_HAVE_DDS
  if (dds) std::printf("  %s\n", dds->summary().c_str());
#endif
  if (loopback) {
    std::printf("  loopback actuators: %llu commands, %llu damping frames, enter %llu, exit %llu\n",
                static_cast<unsigned long long>(loopback->commands()),
                static_cast<unsigned long long>(loopback->damping_frames()),
                static_cast<unsigned long long>(loopback->enter_frames()),
                static_cast<unsigned long long>(loopback->exit_frames()));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_args(argc, argv));
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "imp-target: configuration error:\n%s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "imp-target: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "imp-target: %s\n", e.what());
    return 1;
  }
}
