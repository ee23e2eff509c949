// debounce — pedal inputs sampled at the sample rate, accepted after a stable run.
//
// A level change is accepted once the raw input has shown the new level on n consecutive
// samples, n = max(2, ceil(debounce_us / period_us)): a 5 ms window at any rate, and never a
// single sample (which would pass every bounce). Contact bounce of mechanical foot switches
// lasts 1–5 ms; the latency this adds (5 ms at >= 400 Hz, 2 periods below) is far below what a
// trainee notices on a fluoroscopy pedal. Each input bit is debounced independently.
#pragma once

#include <cstdint>

namespace cathlab::fw {

constexpr std::uint32_t kDebounceUs = 5000;

constexpr std::uint16_t debounce_samples(std::uint32_t period_us, std::uint32_t window_us = kDebounceUs) {
  const std::uint32_t n = period_us == 0 ? 2u : (window_us + period_us - 1u) / period_us;
  return static_cast<std::uint16_t>(n < 2u ? 2u : n);
}

class Debouncer {
 public:
  static constexpr int kInputs = 8;  // low bits of the raw input word

  void set_period(std::uint32_t period_us) { need_ = debounce_samples(period_us); }

  // one raw sample; returns the debounced levels
  std::uint32_t update(std::uint32_t raw) {
    for (int i = 0; i < kInputs; ++i) {
      const std::uint32_t bit = 1u << i;
      if ((raw & bit) == (stable_ & bit)) {
        run_[i] = 0;  // back at the accepted level: a bounce, start over
        continue;
      }
      if (++run_[i] >= need_) {
        stable_ ^= bit;
        run_[i] = 0;
      }
    }
    return stable_;
  }

  std::uint32_t levels() const { return stable_; }
  std::uint16_t samples_needed() const { return need_; }

 private:
  std::uint32_t stable_{0};
  std::uint16_t need_{debounce_samples(1000)};
  std::uint16_t run_[kInputs]{};
};

}  // namespace cathlab::fw
