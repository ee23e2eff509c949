// wire_bench — cost of one RigFrame through the wire: encode + frame, and deframe + decode.
#include <benchmark/benchmark.h>

#include <vector>

#include "cathlab/wire/codec.hpp"

namespace {

using namespace cathlab::wire;

DeviceMessage typical_frame(std::uint32_t k) {
  DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
  m.which_body = cathlab_rig_DeviceMessage_frame_tag;
  auto& f = m.body.frame;
  f.seq = 100000 + k;
  f.t_us = 123456789ull + 1000ull * k;
  f.insertion_counts = static_cast<std::int32_t>(52000 + (k % 300));
  f.twist_counts = -static_cast<std::int32_t>(1800 + (k % 50));
  f.inputs = k & 1u;
  f.sample_period_us = 1000;
  return m;
}

void BM_EncodeAndFrame(benchmark::State& state) {
  std::uint8_t out[kMaxDeviceFrameBytes];
  std::uint32_t k = 0;
  std::size_t n = 0;
  for (auto _ : state) {
    const DeviceMessage m = typical_frame(k++);
    n = encode_device_message(m, out, sizeof out);
    benchmark::DoNotOptimize(out);
  }
  state.counters["bytes_on_wire"] = static_cast<double>(n);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeAndFrame);

void BM_DeframeAndDecode(benchmark::State& state) {
  // a stream of 1024 distinct frames, fed byte by byte as a serial reader would
  std::vector<std::uint8_t> stream;
  std::uint8_t out[kMaxDeviceFrameBytes];
  for (std::uint32_t k = 0; k < 1024; ++k) {
    const std::size_t n = encode_device_message(typical_frame(k), out, sizeof out);
    stream.insert(stream.end(), out, out + n);
  }
  DeviceMessageDecoder d;
  const std::uint8_t start = kDelimiter;
  d.feed(&start, 1, [](const DeviceMessage&) {});
  std::int64_t frames = 0;
  for (auto _ : state) {
    d.feed(stream.data(), stream.size(), [&](const DeviceMessage& m) {
      benchmark::DoNotOptimize(m.body.frame.insertion_counts);
      ++frames;
    });
  }
  if (d.stats().errors() != 0) state.SkipWithError("decoder reported errors");
  state.SetItemsProcessed(frames);
  state.counters["ns_per_frame"] = benchmark::Counter(static_cast<double>(frames),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_frame"] = static_cast<double>(stream.size()) / 1024.0;
}
BENCHMARK(BM_DeframeAndDecode);

}  // namespace
