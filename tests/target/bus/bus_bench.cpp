// Cost of one tick's actuator I/O over the fake bus (a socketpair): send_torques to N joints,
// the in-process actuator emulation answering, and poll draining the N replies. The system
// calls dominate (2N sends + 2N+2 receives per cycle); the SocketCAN backend makes the same
// number of calls on a board.
//
// Baselines (same executable; `imp bench` prints ratio = socketpair / in-memory): the same
// cycle, the same JointBus and actuator emulation over an in-memory bus pair without system
// calls (`BM_SendPollCycle_Baseline/N`, `BM_ControllerSideOfACycle_Baseline`). The ratio is the
// price of the system calls.
#include <benchmark/benchmark.h>

#include <array>
#include <memory>
#include <string>

#include "target/bus/joint_bus.hpp"
#include "target/bus/unix_can_bus.hpp"
#include "tests/target/bus/fake_actuator.hpp"

namespace {

using namespace imp::bus;
using imp::proto::CanFrame;

/// One end of an in-memory bus pair: send() appends to the peer's ring, receive() takes from its
/// own. No system calls, no allocation after construction.
class MemoryBusEnd final : public CanBus {
 public:
  void connect(MemoryBusEnd& peer) { peer_ = &peer; }
  BusStatus send(const CanFrame& frame) override {
    if (peer_->count_ == peer_->ring_.size()) return BusStatus::kWouldBlock;
    peer_->ring_[(peer_->head_ + peer_->count_++) % peer_->ring_.size()] = frame;
    return BusStatus::kOk;
  }
  BusStatus receive(CanFrame& frame) override {
    if (count_ == 0) return BusStatus::kEmpty;
    frame = ring_[head_];
    head_ = (head_ + 1) % ring_.size();
    --count_;
    return BusStatus::kOk;
  }
  const char* name() const override { return "memory"; }

 private:
  MemoryBusEnd* peer_ = this;
  std::array<CanFrame, 64> ring_{};
  std::size_t head_ = 0, count_ = 0;
};

/// The controller's end (a) and the actuators' end (b) of either kind of bus.
struct BusPair {
  std::unique_ptr<CanBus> a, b;
  std::string error;
};

BusPair make_pair(bool in_memory) {
  BusPair out;
  if (in_memory) {
    auto a = std::make_unique<MemoryBusEnd>();
    auto b = std::make_unique<MemoryBusEnd>();
    a->connect(*b);
    b->connect(*a);
    out.a = std::move(a);
    out.b = std::move(b);
    return out;
  }
  auto pair = UnixCanBus::make_socket_pair();
  if (!pair.ok()) {
    out.error = pair.error;
    return out;
  }
  out.a = std::move(pair.a);
  out.b = std::move(pair.b);
  return out;
}

template <bool kInMemory>
void send_poll_cycle(benchmark::State& state) {
  JointBusConfig config;
  config.joint_count = static_cast<std::size_t>(state.range(0));
  BusPair pair = make_pair(kInMemory);
  if (!pair.a) {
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
void BM_SendPollCycle(benchmark::State& state) { send_poll_cycle<false>(state); }
void BM_SendPollCycle_Baseline(benchmark::State& state) { send_poll_cycle<true>(state); }
BENCHMARK(BM_SendPollCycle)->Arg(5)->Arg(8);
BENCHMARK(BM_SendPollCycle_Baseline)->Arg(5)->Arg(8);

// The controller's share only: send_torques and poll, with the emulation outside the timing.
template <bool kInMemory>
void controller_side_of_a_cycle(benchmark::State& state) {
  JointBusConfig config;
  config.joint_count = 5;
  BusPair pair = make_pair(kInMemory);
  if (!pair.a) {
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
void BM_ControllerSideOfACycle(benchmark::State& state) {
  controller_side_of_a_cycle<false>(state);
}
void BM_ControllerSideOfACycle_Baseline(benchmark::State& state) {
  controller_side_of_a_cycle<true>(state);
}
BENCHMARK(BM_ControllerSideOfACycle);
BENCHMARK(BM_ControllerSideOfACycle_Baseline);

}  // namespace

BENCHMARK_MAIN();
