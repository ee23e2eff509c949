// status_text — the device's sticky status bits (RigFrame.status, DeviceInfo.status) in words,
// for every tool that shows them (monitor, the app's HUD and session log).
#pragma once

#include <cstdint>
#include <string>

namespace cathlab::rig {

// the one-line meaning of one StatusBit, or nullptr for a bit the protocol does not define
const char* status_bit_text(std::uint32_t bit);

// "ok", or every set bit in words joined by "; " (an undefined bit as "unknown bit 0x40")
std::string describe_status(std::uint32_t status);

// the short upper-case code of one StatusBit for the fluoroscope's HUD ("ENC ERR"), or "?"
const char* status_bit_code(std::uint32_t bit);
// "" when no bit is set, else "RIG FAULT " and the codes of every set bit ("RIG FAULT ENC ERR CMD REJ")
std::string status_hud_text(std::uint32_t status);

}  // namespace cathlab::rig
