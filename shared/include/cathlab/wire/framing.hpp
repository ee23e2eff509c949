// framing — one message per frame on a serial byte stream:
//
//   frame := COBS( payload || crc32(payload) as 4 bytes little-endian ) 0x00
//
// The deframer takes bytes as they arrive (one at a time from an ISR, or in chunks on the
// host), and hands out only payloads whose COBS and CRC check. Every rejected frame is
// counted under a named error, and decoding restarts at the next 0x00, so garbage, a
// truncated frame, a flipped bit or an oversize frame costs at most the frames it touches.
// A fresh deframer discards bytes until its first 0x00 (the stream may start mid-frame);
// senders therefore emit one 0x00 before their first frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "cathlab/wire/cobs.hpp"
#include "cathlab/wire/crc32.hpp"

namespace cathlab::wire {

constexpr std::uint8_t kDelimiter = 0x00;
constexpr std::size_t kCrcBytes = 4;

// bytes on the wire for a payload of n bytes, delimiter included
constexpr std::size_t frame_max_encoded(std::size_t n) { return cobs_max_encoded(n + kCrcBytes) + 1; }

// writes the frame of payload[0..n) into out; returns bytes written or 0 if cap is too small
std::size_t frame_encode(const std::uint8_t* payload, std::size_t n, std::uint8_t* out, std::size_t cap);

enum class FrameError : std::uint8_t {
  kNone = 0,
  kMidFrameStart,  // bytes before the first delimiter were discarded
  kOversize,       // more bytes than the largest valid frame before a delimiter
  kCobs,           // not valid COBS
  kTooShort,       // decoded block shorter than the CRC
  kCrc,            // CRC mismatch (flipped bits, spliced frames)
};
const char* frame_error_name(FrameError e);

struct DeframerStats {
  std::uint32_t frames_ok{0};
  std::uint32_t bytes{0};
  std::uint32_t idle_delimiters{0};  // empty frames (0x00 0x00): line idle / resync, not an error
  std::uint32_t mid_frame_start{0};
  std::uint32_t oversize{0};
  std::uint32_t cobs{0};
  std::uint32_t too_short{0};
  std::uint32_t crc{0};
  std::uint32_t errors() const { return mid_frame_start + oversize + cobs + too_short + crc; }
};

// non-template core: works on a caller-owned buffer of `cap` bytes
class DeframerCore {
 public:
  enum class Result : std::uint8_t { kNeedMore, kFrame, kError };

  DeframerCore(std::uint8_t* buf, std::size_t cap) : buf_(buf), cap_(cap) {}

  // feeds one byte; on kFrame, payload()/payload_size() hold the checked payload until the
  // next push; on kError, last_error() names it
  Result push(std::uint8_t b);

  const std::uint8_t* payload() const { return buf_; }
  std::size_t payload_size() const { return payload_size_; }
  FrameError last_error() const { return last_error_; }
  const DeframerStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }
  // forget a partial frame and wait for the next delimiter (e.g. after a reconnect)
  void resync() { len_ = 0; synced_ = false; discarding_ = false; }

 private:
  Result fail(FrameError e);
  std::uint8_t* buf_;
  std::size_t cap_;
  std::size_t len_{0};
  std::size_t payload_size_{0};
  bool synced_{false};
  bool discarding_{false};
  bool discarded_unsynced_{false};
  FrameError last_error_{FrameError::kNone};
  DeframerStats stats_{};
};

// the buffer sits in a base listed before DeframerCore so it exists before the core sees it
template <std::size_t Bytes>
struct DeframerStorage {
  std::array<std::uint8_t, Bytes> storage_{};
};

// deframer for payloads of at most MaxPayload bytes, with its own buffer
template <std::size_t MaxPayload>
class Deframer : private DeframerStorage<cobs_max_encoded(MaxPayload + kCrcBytes)>, public DeframerCore {
  using Storage = DeframerStorage<cobs_max_encoded(MaxPayload + kCrcBytes)>;

 public:
  static constexpr std::size_t kBufferBytes = cobs_max_encoded(MaxPayload + kCrcBytes);
  Deframer() : Storage(), DeframerCore(Storage::storage_.data(), kBufferBytes) {}
  Deframer(const Deframer&) = delete;
  Deframer& operator=(const Deframer&) = delete;

  // feeds n bytes; calls on_frame(const uint8_t*, size_t) for every good payload
  template <class OnFrame>
  void feed(const std::uint8_t* data, std::size_t n, OnFrame&& on_frame) {
    for (std::size_t i = 0; i < n; ++i) {
      if (push(data[i]) == Result::kFrame) on_frame(payload(), payload_size());
    }
  }
};

}  // namespace cathlab::wire
