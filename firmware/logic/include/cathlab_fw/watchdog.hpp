// watchdog — when the main loop may feed the independent watchdog.
//
// Feeding on every loop pass would keep a board alive whose sampling interrupt died. The
// keeper feeds only when sample ticks were processed since the last feed, so the watchdog
// resets the MCU if either the timer interrupt or the main loop stops. The IWDG timeout
// (boards: ~100 ms) is longer than the slowest sample period (10 ms at 100 Hz) with margin.
#pragma once

#include <cstdint>

namespace cathlab::fw {

class WatchdogKeeper {
 public:
  // ticks_processed: running count of ticks the main loop has consumed; true = feed now
  bool should_feed(std::uint32_t ticks_processed) {
    if (ticks_processed == last_) return false;
    last_ = ticks_processed;
    ++feeds_;
    return true;
  }
  std::uint32_t feeds() const { return feeds_; }

 private:
  std::uint32_t last_{0};
  std::uint32_t feeds_{0};
};

}  // namespace cathlab::fw
