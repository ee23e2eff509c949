// bench_info — what the bench board reports in DeviceInfo, in one place for board.cpp and for
// the host's qemu bench test (which checks that the DeviceInfo it receives says exactly this).
// A stand-in for the box: a 2000-count insertion encoder (a round number for the bench
// trajectories) and the box's mechanics (hw-schematics/mechanics.json: 20 mm wheel, 40:40 pulleys).
#pragma once

#include <cstdint>

namespace bench_info {

constexpr const char* kBoardId = "qemu-netduino2";
constexpr std::uint8_t kCounterBits = 16;  // the bench source imitates a 16-bit counter
constexpr std::uint32_t kInsertionCountsPerRev = 2000;
constexpr std::uint32_t kTwistCountsPerRev = 4096;
constexpr std::uint32_t kInsertionWheelDiameterUm = 20000;
constexpr std::uint32_t kTwistSleeveTeeth = 40;
constexpr std::uint32_t kTwistEncoderTeeth = 40;

}  // namespace bench_info
