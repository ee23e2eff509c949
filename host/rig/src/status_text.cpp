#include "cathlab/rig/status_text.hpp"

#include <cstdio>

#include "rig.pb.h"

namespace cathlab::rig {

const char* status_bit_text(std::uint32_t bit) {
  switch (bit) {
    case cathlab_rig_StatusBit_STATUS_ENCODER_ERROR: return "encoder error (impossible quadrature step: check the encoder cable)";
    case cathlab_rig_StatusBit_STATUS_UART_OVERRUN: return "uart overrun (the device lost received bytes)";
    case cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED: return "command rejected (the device ignored a malformed or unknown host command)";
    case cathlab_rig_StatusBit_STATUS_WATCHDOG_RESET: return "watchdog reset (the device restarted after a hang)";
    case cathlab_rig_StatusBit_STATUS_SAMPLE_OVERRUN: return "sample overrun (the device missed a sample tick)";
    case cathlab_rig_StatusBit_STATUS_TX_DROPPED: return "tx dropped (the device dropped frames: its send buffer was full)";
    default: return nullptr;
  }
}

const char* status_bit_code(std::uint32_t bit) {
  switch (bit) {
    case cathlab_rig_StatusBit_STATUS_ENCODER_ERROR: return "ENC ERR";
    case cathlab_rig_StatusBit_STATUS_UART_OVERRUN: return "UART OVR";
    case cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED: return "CMD REJ";
    case cathlab_rig_StatusBit_STATUS_WATCHDOG_RESET: return "WDOG RST";
    case cathlab_rig_StatusBit_STATUS_SAMPLE_OVERRUN: return "SMP OVR";
    case cathlab_rig_StatusBit_STATUS_TX_DROPPED: return "TX DROP";
    default: return "?";
  }
}

std::string status_hud_text(std::uint32_t status) {
  if (status == 0) return "";
  std::string out = "RIG FAULT";
  for (std::uint32_t bit = 1; bit != 0; bit <<= 1) {
    if ((status & bit) != 0) out += std::string(" ") + status_bit_code(bit);
  }
  return out;
}

std::string describe_status(std::uint32_t status) {
  if (status == 0) return "ok";
  std::string out;
  for (std::uint32_t bit = 1; bit != 0; bit <<= 1) {
    if ((status & bit) == 0) continue;
    if (!out.empty()) out += "; ";
    if (const char* t = status_bit_text(bit)) {
      out += t;
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "unknown bit 0x%x", bit);
      out += buf;
    }
  }
  return out;
}

}  // namespace cathlab::rig
