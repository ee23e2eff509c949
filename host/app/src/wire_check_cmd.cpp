// cathlab wire-check — the wire protocol in a loopback, no port and no threads: a simulated rig
// trajectory is encoded as real wire frames, pushed through the byte-stream decoder with a few
// injected faults, and the decoded motion is checked against the source.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "cathlab/units.hpp"
#include "cathlab/wire/codec.hpp"
#include "cathlab/wire/sequence.hpp"
#include "command.hpp"

namespace cathlab::app {

int wire_check_main(int argc, char** argv) {
  int frames = 5000;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      char* end = nullptr;
      const long v = std::strtol(argv[++i], &end, 10);
      frames = (*end == '\0' && v > 0 && v <= 10000000) ? static_cast<int>(v) : 0;
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: cathlab wire-check [--frames N]\n");
      return 0;
    }
  }
  if (frames <= 0) {
    std::fprintf(stderr, "wire-check: --frames must be a whole number in 1..10000000\n");
    return 2;
  }
  // simulated rig at 1 kHz: push in a slow sine, twist in a ramp
  std::vector<std::uint8_t> stream;
  std::vector<Counts> sent_ins(frames), sent_tw(frames);
  std::uint8_t buf[wire::kMaxDeviceFrameBytes];
  stream.push_back(wire::kDelimiter);
  for (int k = 0; k < frames; ++k) {
    wire::DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
    m.which_body = cathlab_rig_DeviceMessage_frame_tag;
    auto& f = m.body.frame;
    f.seq = static_cast<std::uint32_t>(k);
    f.t_us = static_cast<std::uint64_t>(k) * 1000u;
    f.insertion_counts = static_cast<std::int32_t>(std::lround(4000.0 * std::sin(k * 1e-3)));
    f.twist_counts = k * 3;
    f.sample_period_us = 1000;
    sent_ins[k] = Counts(f.insertion_counts);
    sent_tw[k] = Counts(f.twist_counts);
    const std::size_t n = wire::encode_device_message(m, buf, sizeof buf);
    if (k % 997 == 500) buf[n / 2] ^= 0x10;  // a flipped bit now and then
    if (k % 1511 == 700) continue;           // and a dropped frame
    stream.insert(stream.end(), buf, buf + n);
  }
  wire::DeviceMessageDecoder dec;
  wire::SeqTracker seq;
  int wrong = 0;
  int good = 0;
  dec.feed(stream.data(), stream.size(), [&](const wire::DeviceMessage& m) {
    const auto& f = m.body.frame;
    seq.on_frame(f.seq);
    ++good;
    if (!(Counts(f.insertion_counts) == sent_ins[f.seq]) || !(Counts(f.twist_counts) == sent_tw[f.seq])) ++wrong;
  });
  const auto st = dec.stats();
  std::printf("cathlab wire-check: wire loopback of a simulated rig trajectory, with injected faults\n");
  std::printf("  frames sent        %d (%zu bytes, %.1f bytes/frame)\n", frames, stream.size(),
              static_cast<double>(stream.size()) / frames);
  std::printf("  frames decoded     %d\n", good);
  std::printf("  crc errors         %u\n", st.frames.crc);
  std::printf("  cobs errors        %u\n", st.frames.cobs);
  std::printf("  lost (seq gaps)    %llu in %llu gaps\n", static_cast<unsigned long long>(seq.lost()),
              static_cast<unsigned long long>(seq.gaps()));
  std::printf("  wrong frames       %d\n", wrong);
  return wrong == 0 ? 0 : 1;
}

}  // namespace cathlab::app
