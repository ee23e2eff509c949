#include "cathlab/wire/framing.hpp"

namespace cathlab::wire {

std::size_t frame_encode(const std::uint8_t* payload, std::size_t n, std::uint8_t* out, std::size_t cap) {
  if (cap == 0) return 0;
  const std::uint32_t crc = crc32(payload, n);
  const std::uint8_t crc_le[kCrcBytes] = {
      static_cast<std::uint8_t>(crc), static_cast<std::uint8_t>(crc >> 8),
      static_cast<std::uint8_t>(crc >> 16), static_cast<std::uint8_t>(crc >> 24)};
  CobsWriter w(out, cap - 1);  // keep room for the delimiter
  w.put(payload, n);
  w.put(crc_le, kCrcBytes);
  const std::size_t len = w.finish();
  if (len == 0) return 0;
  out[len] = kDelimiter;
  return len + 1;
}

const char* frame_error_name(FrameError e) {
  switch (e) {
    case FrameError::kNone: return "none";
    case FrameError::kMidFrameStart: return "mid-frame start";
    case FrameError::kOversize: return "oversize frame";
    case FrameError::kCobs: return "bad COBS";
    case FrameError::kTooShort: return "frame too short";
    case FrameError::kCrc: return "CRC mismatch";
  }
  return "unknown";
}

DeframerCore::Result DeframerCore::fail(FrameError e) {
  last_error_ = e;
  switch (e) {
    case FrameError::kMidFrameStart: ++stats_.mid_frame_start; break;
    case FrameError::kOversize: ++stats_.oversize; break;
    case FrameError::kCobs: ++stats_.cobs; break;
    case FrameError::kTooShort: ++stats_.too_short; break;
    case FrameError::kCrc: ++stats_.crc; break;
    case FrameError::kNone: break;
  }
  return Result::kError;
}

DeframerCore::Result DeframerCore::push(std::uint8_t b) {
  ++stats_.bytes;
  if (b != kDelimiter) {
    if (!synced_) {
      discarded_unsynced_ = true;
      return Result::kNeedMore;
    }
    if (discarding_) return Result::kNeedMore;
    if (len_ >= cap_) {
      // too long to be ours: drop the rest up to the next delimiter, count it once
      discarding_ = true;
      len_ = 0;
      return fail(FrameError::kOversize);
    }
    buf_[len_++] = b;
    return Result::kNeedMore;
  }

  // delimiter: a frame (or a discarded stretch) ends here
  if (!synced_) {
    synced_ = true;
    if (discarded_unsynced_) {
      discarded_unsynced_ = false;
      return fail(FrameError::kMidFrameStart);
    }
    return Result::kNeedMore;
  }
  if (discarding_) {
    discarding_ = false;
    return Result::kNeedMore;
  }
  const std::size_t n = len_;
  len_ = 0;
  if (n == 0) {
    ++stats_.idle_delimiters;
    return Result::kNeedMore;
  }
  const std::ptrdiff_t m = cobs_decode(buf_, n, buf_);
  if (m < 0) return fail(FrameError::kCobs);
  if (static_cast<std::size_t>(m) < kCrcBytes) return fail(FrameError::kTooShort);
  const std::size_t p = static_cast<std::size_t>(m) - kCrcBytes;
  const std::uint32_t got = static_cast<std::uint32_t>(buf_[p]) | (static_cast<std::uint32_t>(buf_[p + 1]) << 8) |
                            (static_cast<std::uint32_t>(buf_[p + 2]) << 16) |
                            (static_cast<std::uint32_t>(buf_[p + 3]) << 24);
  if (got != crc32(buf_, p)) return fail(FrameError::kCrc);
  payload_size_ = p;
  ++stats_.frames_ok;
  last_error_ = FrameError::kNone;
  return Result::kFrame;
}

}  // namespace cathlab::wire
