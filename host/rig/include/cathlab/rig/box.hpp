// box — what a trainer box built from this repository is: the F411 board's UART settings and
// encoders (firmware/boards/cathlab_f411/pinmap.json) and the box's mechanics
// (hw-schematics/mechanics.json), read at build time from the files the firmware is built from.
// The host's port defaults come from here; the nominal scales come from the DeviceInfo a box
// reports, and from here only for firmware too old to report its mechanics.
#pragma once

#include <cstdint>

#include "cathlab_box/pinmap.h"

namespace cathlab::rig::box {

constexpr int kBaud = static_cast<int>(pinmap::kBaud);  // USART1, 8N1, no flow control
constexpr std::uint32_t kInsertionCountsPerRev = pinmap::kInsertionCountsPerRev;
constexpr std::uint32_t kTwistCountsPerRev = pinmap::kTwistCountsPerRev;
constexpr std::uint32_t kInsertionWheelDiameterUm = pinmap::kInsertionWheelDiameterUm;
constexpr std::uint32_t kTwistSleeveTeeth = pinmap::kTwistSleeveTeeth;
constexpr std::uint32_t kTwistEncoderTeeth = pinmap::kTwistEncoderTeeth;

}  // namespace cathlab::rig::box
