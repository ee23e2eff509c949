#include "cathlab/wire/cobs.hpp"

namespace cathlab::wire {

void CobsWriter::open_block() {
  code_pos_ = pos_;
  code_ = 1;
  if (pos_ < cap_) {
    ++pos_;  // reserve the code byte
  } else {
    overflow_ = true;
  }
}

void CobsWriter::close_block() {
  if (!overflow_) out_[code_pos_] = code_;
}

void CobsWriter::put(std::uint8_t b) {
  if (overflow_) return;
  if (b == 0) {
    close_block();
    open_block();
    return;
  }
  if (pos_ >= cap_) {
    overflow_ = true;
    return;
  }
  out_[pos_++] = b;
  if (++code_ == 0xFF) {  // a full block of 254 data bytes carries no implicit zero
    close_block();
    open_block();
  }
}

std::size_t CobsWriter::finish() {
  if (overflow_) return 0;
  close_block();
  return pos_;
}

std::ptrdiff_t cobs_decode(const std::uint8_t* in, std::size_t n, std::uint8_t* out) {
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < n) {
    const std::uint8_t code = in[i++];
    if (code == 0) return -1;
    for (std::uint8_t k = 1; k < code; ++k) {
      if (i >= n) return -1;
      const std::uint8_t b = in[i++];
      if (b == 0) return -1;
      out[o++] = b;
    }
    if (code != 0xFF && i < n) out[o++] = 0;
  }
  return static_cast<std::ptrdiff_t>(o);
}

}  // namespace cathlab::wire
