// Cost of one tick's actuator I/O over the fake bus (a socketpair): send_torques to N joints,
// the in-process actuator emulation answering, and poll draining the N replies. The system
// calls dominate (2N sends + 2N+2 receives per cycle); the SocketCAN backend makes the same
// number of calls on a board.
#include <benchmark/benchmark.h>

#include <array>

#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "tests/target/bus/fake_actuator.hpp"

namespace {

using namespace imp::bus;

void BM_SendPollCycle(benchmark::State& state) {
  JointBusConfig config;
  config.joint_count = static_cast<std::size_t>(state.range(0));
  auto pair = UnixCanBus::make_socket_pair();
  if (!pair.ok()) {
    state.SkipWithError(pair.error.c_str());
    return;
  }
  JointBus joints(*pair.a, config);
  imp::test::FakeActuators actuators(*pair.b, config);
  std::array<double, 8> tau{0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8};
  const std::span<const double> tau_n(tau.data(), config.joint_count);
  std::int64_t now_ns = 0;
  std::uint64_t replies = 0;
  for (auto _ : state) {
    const SendResult s = joints.send_torques(tau_n);
    benchmark::DoNotOptimize(s);
    actuators.serve();
    const PollResult p = joints.poll(now_ns);
    replies += p.replies;
    now_ns += 5'000'000;
  }
  state.counters["replies_per_cycle"] =
      static_cast<double>(replies) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SendPollCycle)->Arg(5)->Arg(8);

// The controller's share only: send_torques and poll, with the emulation outside the timing.
void BM_ControllerSideOfACycle(benchmark::State& state) {
  JointBusConfig config;
  config.joint_count = 5;
  auto pair = UnixCanBus::make_socket_pair();
  if (!pair.ok()) {
    state.SkipWithError(pair.error.c_str());
    return;
  }
  JointBus joints(*pair.a, config);
  imp::test::FakeActuators actuators(*pair.b, config);
  const std::array<double, 5> tau{0.1, -0.2, 0.3, -0.4, 0.5};
  std::int64_t now_ns = 0;
  for (auto _ : state) {
    const SendResult s = joints.send_torques(tau);
    benchmark::DoNotOptimize(s);
    state.PauseTiming();
    actuators.serve();
    state.ResumeTiming();
    const PollResult p = joints.poll(now_ns);
    benchmark::DoNotOptimize(p);
    now_ns += 5'000'000;
  }
}
BENCHMARK(BM_ControllerSideOfACycle);

}  // namespace

BENCHMARK_MAIN();
