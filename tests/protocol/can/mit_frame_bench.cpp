// Cost of the MIT frame codec: one command encode, one reply decode (per joint per tick).
// Baselines (same executable; `imp bench` prints ratio = codec / baseline): the least any codec
// of an 8-byte payload does — BM_EncodeCommandFrame_Baseline copies 8 ready bytes into the frame
// and sets its identifier and length, the two decode baselines copy the 8 payload bytes out.
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <cstring>

#include "protocol/can/mit_frame.hpp"

namespace {

using imp::proto::CanFrame;
namespace mit = imp::proto::mit;

void BM_EncodeCommandFrame(benchmark::State& state) {
  const mit::ActuatorScaling s;
  mit::Command c{0.3, -1.2, 0.0, 0.0, 2.5};
  CanFrame frame;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c);
    const mit::EncodeResult r = mit::encode_command_frame(3, c, s, frame);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(frame);
    c.t_nm += 1e-6;
  }
}
BENCHMARK(BM_EncodeCommandFrame);

void BM_EncodeCommandFrame_Baseline(benchmark::State& state) {
  std::array<std::uint8_t, 8> payload{0x7f, 0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc, 0xde};
  CanFrame frame;
  for (auto _ : state) {
    benchmark::DoNotOptimize(payload);
    frame.can_id = 3;
    frame.len = 8;
    std::memcpy(frame.data.data(), payload.data(), payload.size());
    benchmark::DoNotOptimize(frame);
    ++payload[7];
  }
}
BENCHMARK(BM_EncodeCommandFrame_Baseline);

// The decode baselines: the frame's 8 payload bytes copied out.
void decode_baseline(benchmark::State& state, const CanFrame& frame) {
  std::array<std::uint8_t, 8> out{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(frame);
    std::memcpy(out.data(), frame.data.data(), out.size());
    benchmark::DoNotOptimize(out);
  }
}

void BM_DecodeReplyFrame(benchmark::State& state) {
  const mit::ActuatorScaling s;
  CanFrame frame;
  (void)mit::encode_reply_frame(0, mit::Reply{3, 0.7, -2.0, 1.5}, s, frame);
  mit::Reply r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(frame);
    const mit::DecodeStatus st = mit::decode_reply_frame(frame, s, r);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_DecodeReplyFrame);

void BM_DecodeReplyFrame_Baseline(benchmark::State& state) {
  CanFrame frame;
  (void)mit::encode_reply_frame(0, mit::Reply{3, 0.7, -2.0, 1.5}, mit::ActuatorScaling{}, frame);
  decode_baseline(state, frame);
}
BENCHMARK(BM_DecodeReplyFrame_Baseline);

void BM_DecodeCommandFrame(benchmark::State& state) {
  const mit::ActuatorScaling s;
  CanFrame frame;
  (void)mit::encode_command_frame(3, mit::Command{0.3, -1.2, 10.0, 0.5, 2.5}, s, frame);
  mit::Command c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(frame);
    const mit::DecodeStatus st = mit::decode_command_frame(frame, s, c);
    benchmark::DoNotOptimize(st);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_DecodeCommandFrame);

void BM_DecodeCommandFrame_Baseline(benchmark::State& state) {
  CanFrame frame;
  (void)mit::encode_command_frame(3, mit::Command{0.3, -1.2, 10.0, 0.5, 2.5},
                                  mit::ActuatorScaling{}, frame);
  decode_baseline(state, frame);
}
BENCHMARK(BM_DecodeCommandFrame_Baseline);

}  // namespace

BENCHMARK_MAIN();
