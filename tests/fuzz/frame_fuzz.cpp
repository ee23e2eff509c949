// fuzz target "frame": the shared deframer and message decoders (COBS + CRC-32 + nanopb) on
// arbitrary bytes, fed in chunks whose sizes come from the input, as the host's reader thread
// and the firmware's rx loop see them. Checks beyond "no crash / no UB":
//   - the statistics add up (every byte counted; every frame ok or counted under one error),
//   - a payload never exceeds the decoder's maximum,
//   - an accepted message re-encodes, and its re-encoding decodes to the same bytes again,
//   - framing round-trips: the input itself, framed, comes back out unchanged.
#include <cstdint>
#include <cstring>
#include <vector>

#include "cathlab/wire/codec.hpp"
#include "cathlab/wire/framing.hpp"
#include "fuzz_check.hpp"

using namespace cathlab::wire;

namespace {

template <class Msg, std::size_t MaxPayload>
void decode_stream(const std::uint8_t* data, std::size_t size) {
  MessageDecoder<Msg, MaxPayload> dec;
  std::size_t i = 0;
  std::size_t chunk = 1;
  std::uint32_t got = 0;
  while (i < size) {
    const std::size_t n = (chunk < size - i) ? chunk : size - i;
    dec.feed(data + i, n, [&](const Msg& m) {
      ++got;
      FUZZ_CHECK(m.which_body != 0);
      std::uint8_t a[MaxPayload + 16];
      const std::size_t na = encode_payload(m, a, sizeof a);
      FUZZ_CHECK(na > 0 && na <= MaxPayload);
      Msg back{};
      FUZZ_CHECK(decode_payload(a, na, back) == DecodeError::kNone);
      std::uint8_t b[MaxPayload + 16];
      const std::size_t nb = encode_payload(back, b, sizeof b);
      FUZZ_CHECK(nb == na && std::memcmp(a, b, na) == 0);
    });
    i += n;
    chunk = (data[i - 1] % 61) + 1;  // next chunk size from the data itself
  }
  const DecoderStats s = dec.stats();
  FUZZ_CHECK(s.frames.bytes == size);
  FUZZ_CHECK(s.messages_ok == got);
  FUZZ_CHECK(s.frames.frames_ok == s.messages_ok + s.protobuf + s.no_body);
}

void framing_round_trip(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kMax = 300;
  if (size > kMax) size = kMax;
  std::vector<std::uint8_t> wire(frame_max_encoded(kMax) + 1);
  wire[0] = kDelimiter;
  const std::size_t n = frame_encode(data, size, wire.data() + 1, wire.size() - 1);
  FUZZ_CHECK(n > 0 && n <= frame_max_encoded(size));
  FUZZ_CHECK(wire[n] == kDelimiter);
  for (std::size_t k = 1; k < n; ++k) FUZZ_CHECK(wire[k] != kDelimiter);  // no 0x00 inside a frame
  Deframer<kMax> d;
  int frames = 0;
  d.feed(wire.data(), n + 1, [&](const std::uint8_t* p, std::size_t m) {
    ++frames;
    FUZZ_CHECK(m == size && (size == 0 || std::memcmp(p, data, size) == 0));
  });
  // an empty payload still carries its CRC, so it is a frame, not an idle delimiter
  FUZZ_CHECK(frames == 1);
  FUZZ_CHECK(d.stats().errors() == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  decode_stream<DeviceMessage, kMaxDevicePayload>(data, size);
  decode_stream<HostCommand, kMaxHostPayload>(data, size);
  framing_round_trip(data, size);
  return 0;
}
