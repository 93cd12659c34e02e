// Cost of the MIT frame codec: one command encode, one reply decode (per joint per tick).
#include <benchmark/benchmark.h>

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

}  // namespace

BENCHMARK_MAIN();
