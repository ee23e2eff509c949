// status — sticky error flags of RigFrame.status / DeviceInfo.status (ODrive-style).
//
// A flag is set when its condition happens and stays set until the host sends clear_status (or
// the device resets), so a host that missed frames still learns that something went wrong.
// Each condition also has a counter that never clears, for tests and diagnostics.
#pragma once

#include <cstdint>

#include "rig.pb.h"

namespace cathlab::fw {

enum class Fault : std::uint8_t {
  kEncoder = 0,       // STATUS_ENCODER_ERROR
  kUartOverrun,       // STATUS_UART_OVERRUN
  kCommandRejected,   // STATUS_COMMAND_REJECTED
  kWatchdogReset,     // STATUS_WATCHDOG_RESET
  kSampleOverrun,     // STATUS_SAMPLE_OVERRUN
  kTxDropped,         // STATUS_TX_DROPPED
  kCount
};

constexpr std::uint32_t fault_bit(Fault f) {
  switch (f) {
    case Fault::kEncoder: return cathlab_rig_StatusBit_STATUS_ENCODER_ERROR;
    case Fault::kUartOverrun: return cathlab_rig_StatusBit_STATUS_UART_OVERRUN;
    case Fault::kCommandRejected: return cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED;
    case Fault::kWatchdogReset: return cathlab_rig_StatusBit_STATUS_WATCHDOG_RESET;
    case Fault::kSampleOverrun: return cathlab_rig_StatusBit_STATUS_SAMPLE_OVERRUN;
    case Fault::kTxDropped: return cathlab_rig_StatusBit_STATUS_TX_DROPPED;
    case Fault::kCount: break;
  }
  return 0;
}

class StatusFlags {
 public:
  void raise(Fault f, std::uint32_t times = 1) {
    if (times == 0) return;
    bits_ |= fault_bit(f);
    counts_[static_cast<int>(f)] += times;
  }
  void clear() { bits_ = 0; }
  std::uint32_t bits() const { return bits_; }
  std::uint32_t count(Fault f) const { return counts_[static_cast<int>(f)]; }

 private:
  std::uint32_t bits_{0};
  std::uint32_t counts_[static_cast<int>(Fault::kCount)]{};
};

}  // namespace cathlab::fw
