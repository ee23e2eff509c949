// fuzz target "fw_command": the firmware's host-command path (firmware/logic command.cpp) on the
// fake board of tests/firmware. The input is a script of operations, so the fuzzer reaches the
// command semantics and not only the CRC check:
//   byte 0         board: bit 0 bench encoder source, bit 1 a nearly full tx ring
//   then ops       op = b & 3, k = b >> 2:
//     0  k+1 raw bytes into rx (garbage, truncated or spliced frames), then one main-loop pass
//     1  k+1 timer ticks, each followed by a main-loop pass
//     2  a well-framed command: the next (k % 48) bytes as its protobuf payload
//     3  encoder and pedal levels from the next 3 bytes
// Checks: the device only ever emits frames the host decodes (no error of any kind), the
// sample rate stays within [kMinRateHz, kMaxRateHz], frames' seq never goes backwards.
#include <cstdint>
#include <memory>
#include <vector>

#include "cathlab/wire/codec.hpp"
#include "cathlab/wire/framing.hpp"
#include "cathlab_fw/app.hpp"
#include "fake_board.hpp"
#include "fuzz_check.hpp"

using namespace cathlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  fake::reset();
  auto& b = fake::board();
  b.info.bench_encoder = (data[0] & 1) != 0;
  if (data[0] & 2) b.tx_capacity = 40;
  auto app = std::make_unique<fw::App>();
  fake::Host host;
  app->init();
  bool have_seq = false;
  std::uint32_t last_seq = 0;
  auto drain = [&] {
    const fake::Decoded d = host.drain();
    for (const auto& f : d.frames) {
      if (have_seq) FUZZ_CHECK(f.seq > last_seq);
      last_seq = f.seq;
      have_seq = true;
    }
    FUZZ_CHECK(host.stats().errors() == 0);
    FUZZ_CHECK(app->rate_hz() >= fw::kMinRateHz && app->rate_hz() <= fw::kMaxRateHz);
  };
  drain();
  if (data[0] & 2) b.tx_capacity = 40;  // drain() gave the room back
  std::size_t i = 1;
  int ticks = 0;
  while (i < size && ticks < 20000) {
    const std::uint8_t op = data[i] & 3;
    const std::size_t k = data[i] >> 2;
    ++i;
    switch (op) {
      case 0: {
        for (std::size_t j = 0; j <= k && i < size; ++j) b.rx.push_back(data[i++]);
        app->poll();
        break;
      }
      case 1:
        for (std::size_t j = 0; j <= k; ++j, ++ticks) {
          b.tick();
          app->poll();
        }
        break;
      case 2: {
        const std::size_t n = std::min(k % 48, size - i);
        std::uint8_t frame[wire::frame_max_encoded(48) + 1];
        frame[0] = wire::kDelimiter;
        const std::size_t m = wire::frame_encode(data + i, n, frame + 1, sizeof frame - 1);
        FUZZ_CHECK(m > 0);
        for (std::size_t j = 0; j < m + 1; ++j) b.rx.push_back(frame[j]);
        i += n;
        app->poll();
        break;
      }
      default: {
        if (size - i < 3) { i = size; break; }
        b.raw[fw::kInsertion] += static_cast<std::uint32_t>(static_cast<std::int8_t>(data[i]));
        b.raw[fw::kTwist] += static_cast<std::uint32_t>(static_cast<std::int8_t>(data[i + 1]));
        b.inputs = data[i + 2] & 0x3u;
        if (data[i + 2] & 4) b.index[fw::kInsertion] = true, b.index_raw[fw::kInsertion] = b.raw[fw::kInsertion];
        i += 3;
        break;
      }
    }
    drain();
    if (data[0] & 2) b.tx_capacity = 40;
  }
  return 0;
}
