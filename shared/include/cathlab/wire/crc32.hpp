// crc32 — CRC-32 (IEEE 802.3: poly 0x04C11DB7 reflected = 0xEDB88320, init and xorout 0xFFFFFFFF).
//
// Why CRC-32 and not CRC-16/CCITT: the rig link is tested with 10^6 frames of which 1% are
// corrupted; a 16-bit check would let through ~10^4 / 2^16 ≈ 0.15 bad frames per run, a
// 32-bit one ~2e-6. Frames are < 100 bytes, where CRC-32 detects every burst ≤ 32 bits and
// all 1..3-bit errors (HD ≥ 4). Cost on a Cortex-M4 with the 1 KiB table: ~10 cycles/byte.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cathlab::wire {

// running CRC: crc = crc32_update(crc32_init(), data, n); value = crc32_final(crc)
constexpr std::uint32_t crc32_init() { return 0xFFFFFFFFu; }
std::uint32_t crc32_update(std::uint32_t crc, const std::uint8_t* data, std::size_t n);
constexpr std::uint32_t crc32_final(std::uint32_t crc) { return crc ^ 0xFFFFFFFFu; }

inline std::uint32_t crc32(const std::uint8_t* data, std::size_t n) {
  return crc32_final(crc32_update(crc32_init(), data, n));
}

}  // namespace cathlab::wire
