// The whole control tick — CAN poll and decode, snapshot handoff, path sample, active-triangle
// lookup, barycentric map, normal shading, frame, forward kinematics, Jacobian, gravity, the
// stiffness law, safety and the CAN encode — on an 8192-class patch (a sphere cap with 4096
// vertices, ≈ 7 800 triangles: a disc of 4096 vertices cannot hold more).
//
// Each tick's compute time goes into the controller's own histogram (what telemetry reports);
// the benchmark prints its median and p99.9 (counters median_us, p999_us) next to a baseline
// measured in the same run:
//   BM_Tick/MemoryBus       the tick with an in-memory bus (no system calls);
//   BM_Tick/SocketPairBus   the same over the real Unix-socket bus (≈ 11 system calls per tick);
//   BM_Tick_Baseline        the stiffness law alone (FK + Jacobian + gravity + law), the part of
//                           the tick that no lookup, map, safety or CAN work can avoid.
// A snapshot is offered before every 7th tick (200 Hz ticks, 30 Hz camera), outside the timing
// but on the benchmark's own thread, so its decode, grid and velocity estimate (about 2 MB of
// memory traffic for 4 096 vertices) leave the next tick a cold cache. Counters swap_median_us
// and swap_p99_us are those ticks' alone, steady_p999_us the others'.
// `imp bench` prints ratio = tick / law. Goal (DESIGN.md section 9): median ≤ 5 µs, p99.9 ≤ 20 µs
// of compute for the tick with an in-memory bus. Counter stalls_per_ms (see report()) compares
// the rate of > 12 µs samples of the tick with that of the law alone.
//   controller_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>
#include <memory>

#include "protocol/can/mit_frame.hpp"
#include "shared/paths/path_builders.hpp"
#include "shared/rt/clock.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "target/control/controller.hpp"
#include "tests/support/patch_fixtures.hpp"
#include "tests/target/bus/fake_actuator.hpp"
#include "tests/target/robot/arm_fixture.hpp"

namespace imp::control {
namespace {

/// A CanBus without system calls: every command frame is answered at once from memory with a
/// reply of the motor's fixed state (so the controller sees fresh feedback every tick).
class MemoryActuatorBus final : public bus::CanBus {
 public:
  explicit MemoryActuatorBus(const bus::JointBusConfig& c) : config_(c) {}
  void set_q(std::size_t j, double q) { q_[j] = q; }
  bus::BusStatus send(const proto::CanFrame& frame) override {
    ++counters_.sent;
    for (std::size_t j = 0; j < config_.joint_count; ++j) {
      if (frame.id() != static_cast<std::uint32_t>(config_.actuators[j].id)) continue;
      if (count_ == pending_.size()) return bus::BusStatus::kWouldBlock;
      (void)proto::mit::encode_reply_frame(
          static_cast<std::uint32_t>(config_.actuators[j].reply_can_id),
          {static_cast<std::uint8_t>(config_.actuators[j].id), q_[j], 0.0, 0.0},
          config_.actuators[j].scaling, pending_[(head_ + count_++) % pending_.size()]);
    }
    return bus::BusStatus::kOk;
  }
  bus::BusStatus receive(proto::CanFrame& frame) override {
    if (count_ == 0) return bus::BusStatus::kEmpty;
    frame = pending_[head_];
    head_ = (head_ + 1) % pending_.size();
    --count_;
    ++counters_.received;
    return bus::BusStatus::kOk;
  }
  const char* name() const override { return "memory"; }

 private:
  bus::JointBusConfig config_;
  std::array<double, proto::kMaxJoints> q_{};
  std::array<proto::CanFrame, 64> pending_{};
  std::size_t head_ = 0, count_ = 0;
};

struct World {
  World() {
    const robot::ParseResult r = robot::parse_urdf_file(test::arm_urdf_path());
    if (!r.model) {
      std::fprintf(stderr, "controller_bench: %s\n", r.error.c_str());
      std::exit(1);
    }
    model = *r.model;
    bus_config.joint_count = model.num_joints();
    patch = test::make_sphere_cap_patch(0.10, 0.034, 0.000958, geo::Vec3(0.26, 0.025, 0.08));
    patch->topology.session_id = 1;
    robot::RobotWorkspace ws(model);
    robot::JointVector seed = robot::JointVector::Zero(5);
    seed << 0.0, 0.3, 0.6, 0.6, 0.0;
    q = robot::solve_tool_ik(model, {0.26, 0.025, 0.21}, {0, 0, -1}, seed, ws).q_rad;
    if (paths::build_circle({0, 0}, 0.025, 0.02, 0.0, false, 0.03, task.path) !=
        paths::PathError::kOk)
      std::exit(1);
  }
  robot::RobotModel model;
  bus::JointBusConfig bus_config;
  std::unique_ptr<test::PatchFixture> patch;
  robot::JointVector q;
  Task task;
};

World& world() {
  static World w;
  return w;
}

// Counter stalls_per_ms: samples longer than kStallUs per millisecond of measured time. An
// interruption of the machine (an interrupt, the hypervisor) lands on the code being timed at
// the same rate per millisecond whatever that code is, while a slow path of the tick would
// raise the tick's rate above its baseline's: equal rates say the p99.9 is the machine's.
constexpr int kStallUs = 12;

void report(benchmark::State& state, const rt::Histogram& h) {
  state.counters["median_us"] = static_cast<double>(h.quantile_ns(0.5)) * 1e-3;
  state.counters["p99_us"] = static_cast<double>(h.quantile_ns(0.99)) * 1e-3;
  state.counters["p999_us"] = static_cast<double>(h.quantile_ns(0.999)) * 1e-3;
  state.counters["max_us"] = static_cast<double>(h.max_ns()) * 1e-3;
  std::uint64_t stalls = 0;
  for (int i = kStallUs; i < rt::Histogram::kBuckets; ++i) stalls += h.bucket(i);
  const double measured_ms = h.mean_ns() * static_cast<double>(h.count()) * 1e-6;
  state.counters["stalls_per_ms"] = measured_ms > 0.0 ? static_cast<double>(stalls) / measured_ms : 0.0;
}

template <class Serve>
void run_ticks(benchmark::State& state, bus::CanBus& can, Serve&& serve) {
  World& w = world();
  bus::JointBus joints(can, w.bus_config);
  auto controller = std::make_unique<Controller>(ControllerConfig{}, w.model, joints);
  if (controller->set_task(w.task) != OfferStatus::kOk ||
      controller->offer_topology(w.patch->topology) != OfferStatus::kOk) {
    state.SkipWithError("setup failed");
    return;
  }
  std::int64_t now = rt::kNsPerSecond;
  std::uint64_t seq = 0;
  controller->start(now);
  // Warm-up: blend onto the path.
  for (int i = 0; i < 2000; ++i) {
    if (i % 7 == 0) (void)controller->offer_snapshot(w.patch->state, now, ++seq, 1);
    (void)controller->tick(now);
    serve();
    now += 5 * rt::kNsPerMs;
  }
  Telemetry t;
  rt::Histogram steady, swap;  // ticks without and with a new snapshot
  std::uint64_t tracking = 0;
  for (auto _ : state) {
    const bool fresh = seq % 7 == 0;
    if (fresh) {
      state.PauseTiming();
      (void)controller->offer_snapshot(w.patch->state, now, ++seq, 1);
      state.ResumeTiming();
    } else {
      ++seq;
    }
    const std::int64_t t0 = rt::monotonic_ns();
    const Mode m = controller->tick(now);
    (fresh ? swap : steady).record(rt::monotonic_ns() - t0);
    if (m == Mode::kTracking) ++tracking;
    serve();
    while (controller->pop_telemetry(t)) {
    }
    now += 5 * rt::kNsPerMs;
  }
  if (tracking != static_cast<std::uint64_t>(state.iterations()))
    state.SkipWithError("the controller left TRACKING");
  rt::Histogram all = steady;
  all.merge(swap);
  report(state, all);
  state.counters["swap_median_us"] = static_cast<double>(swap.quantile_ns(0.5)) * 1e-3;
  state.counters["swap_p99_us"] = static_cast<double>(swap.quantile_ns(0.99)) * 1e-3;
  state.counters["steady_p999_us"] = static_cast<double>(steady.quantile_ns(0.999)) * 1e-3;
  state.counters["triangles"] = w.patch->topology.triangle_count;
}

enum class BusKind { kMemory, kSocketPair };

void BM_Tick(benchmark::State& state, BusKind kind) {
  if (kind == BusKind::kMemory) {
    MemoryActuatorBus can(world().bus_config);
    for (std::size_t j = 0; j < world().model.num_joints(); ++j)
      can.set_q(j, world().q[static_cast<Eigen::Index>(j)]);
    run_ticks(state, can, [] {});
  } else {
    auto pair = bus::UnixCanBus::make_socket_pair();
    test::FakeActuators act(*pair.b, world().bus_config);
    for (std::size_t j = 0; j < world().model.num_joints(); ++j)
      act.motor(j).q_rad = world().q[static_cast<Eigen::Index>(j)];
    run_ticks(state, *pair.a, [&] { act.serve(); });
  }
}

// The baseline of both: the stiffness law alone on the same model and joints.
void BM_Tick_Baseline(benchmark::State& state) {
  World& w = world();
  robot::RobotWorkspace ws(w.model);
  StiffnessOutput out;
  const StiffnessGains gains;
  Eigen::Isometry3d T_d = Eigen::Isometry3d::Identity();
  T_d.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_d.translation() = Eigen::Vector3d(0.26, 0.025, 0.215);
  const robot::JointVector qd = robot::JointVector::Constant(5, 0.01);
  rt::Histogram h;
  for (auto _ : state) {
    const std::int64_t t0 = rt::monotonic_ns();
    benchmark::DoNotOptimize(compute_stiffness_torques(w.model, gains, w.q, qd, T_d, ws, out));
    h.record(rt::monotonic_ns() - t0);
    T_d.translation().x() += 1e-9;
  }
  report(state, h);
}

// No fixed iteration counts: Google Benchmark appends them to the names ("/iterations:N"), and
// the baseline pairing needs BM_Tick_Baseline to be the plain family name.
BENCHMARK(BM_Tick_Baseline);
BENCHMARK_CAPTURE(BM_Tick, MemoryBus, BusKind::kMemory);
BENCHMARK_CAPTURE(BM_Tick, SocketPairBus, BusKind::kSocketPair);

}  // namespace
}  // namespace imp::control

BENCHMARK_MAIN();
