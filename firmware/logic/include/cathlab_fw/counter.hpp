// counter — wrap-safe accumulation of a hardware quadrature counter into 32-bit counts.
//
// A timer in encoder mode counts modulo 2^bits (bits = 16 on TIM3/TIM4-class timers, 32 on
// TIM2/TIM5). Between two samples the counter moves by d = (raw - last) mod 2^bits; reading it
// as a signed bits-wide number gives the true motion as long as |motion| < 2^(bits-1) per sample
// period. Accumulating d into an int32 modulo 2^32 extends any width to the 32-bit counts of the
// wire (RigFrame.*_counts wrap mod 2^32 and the host takes deltas with cathlab::count_delta).
// A jump of 2^(bits-2) or more in one period is not a plausible motion (a 16-bit counter would
// then be one more jump away from aliasing); it is reported as an encoder error but still
// accumulated, so a single glitch shifts the count instead of freezing it.
#pragma once

#include <cstdint>

namespace cathlab::fw {

// sign-extends the low `bits` bits of (b - a): the wrap-safe delta of a bits-wide counter
constexpr std::int32_t counter_delta(std::uint32_t a, std::uint32_t b, std::uint8_t bits) {
  const std::uint32_t d = b - a;
  if (bits >= 32) return static_cast<std::int32_t>(d);
  const std::uint32_t mask = (1u << bits) - 1u;
  const std::uint32_t sign = 1u << (bits - 1);
  const std::uint32_t m = d & mask;
  return static_cast<std::int32_t>((m ^ sign) - sign);
}

class CounterExtender {
 public:
  // bits: hardware counter width in [2, 32]; raw: its value now (becomes count 0)
  void reset(std::uint8_t bits, std::uint32_t raw) {
    bits_ = bits;
    last_raw_ = raw;
    counts_ = 0;
  }

  // takes a new reading; returns false if the step was implausibly large (see design note)
  bool update(std::uint32_t raw) {
    const std::int32_t d = counter_delta(last_raw_, raw, bits_);
    last_raw_ = raw;
    counts_ = add(counts_, d);
    return !implausible(d);
  }

  // counts at a raw value latched since the last update (index pulse): same extension, relative
  // to the last reading, without moving the accumulator
  std::int32_t counts_at(std::uint32_t raw) const { return add(counts_, counter_delta(last_raw_, raw, bits_)); }

  // zero: the current position becomes count 0
  void zero() { counts_ = 0; }

  std::int32_t counts() const { return counts_; }
  std::uint32_t last_raw() const { return last_raw_; }
  std::uint8_t bits() const { return bits_; }

 private:
  static std::int32_t add(std::int32_t a, std::int32_t d) {
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(a) + static_cast<std::uint32_t>(d));
  }
  bool implausible(std::int32_t d) const {
    const std::uint32_t limit = 1u << (bits_ - 2);
    const std::uint32_t mag = d < 0 ? 0u - static_cast<std::uint32_t>(d) : static_cast<std::uint32_t>(d);
    return mag >= limit;
  }
  std::uint8_t bits_{32};
  std::uint32_t last_raw_{0};
  std::int32_t counts_{0};
};

}  // namespace cathlab::fw
