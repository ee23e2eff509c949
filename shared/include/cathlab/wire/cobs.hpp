// cobs — Consistent Overhead Byte Stuffing (Cheshire & Baker 1999).
//
// Removes every 0x00 from a block so that 0x00 can delimit frames on a byte stream; worst-case
// overhead is 1 byte per 254 plus one. The writer is incremental so a frame can be encoded
// straight from (payload, crc) without a staging copy — useful on the MCU's small stack.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cathlab::wire {

constexpr std::size_t cobs_max_encoded(std::size_t n) { return n + n / 254 + 1; }

// incremental encoder into a caller buffer; overflowed() tells if cap was too small
class CobsWriter {
 public:
  CobsWriter(std::uint8_t* out, std::size_t cap) : out_(out), cap_(cap) { open_block(); }
  void put(std::uint8_t b);
  void put(const std::uint8_t* data, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) put(data[i]);
  }
  // closes the last block; returns the encoded length, or 0 on overflow
  std::size_t finish();
  bool overflowed() const { return overflow_; }

 private:
  void open_block();
  void close_block();
  std::uint8_t* out_;
  std::size_t cap_;
  std::size_t code_pos_{0};
  std::size_t pos_{0};
  std::uint8_t code_{1};
  bool overflow_{false};
};

// decodes n bytes (no delimiter) into out (may alias in: decoding never overtakes reading).
// returns the decoded length, or -1 if the block is not valid COBS (a 0x00 inside, or a
// code byte that points past the end).
std::ptrdiff_t cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out);

}  // namespace cathlab::wire
