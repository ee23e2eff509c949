// bit_flips — the corruption the simulated rig and the wire soak inject into a frame: k distinct
// bits flipped (a bit flipped twice would be no corruption at all), k ≤ 3, positions from rng.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>

namespace cathlab::rig {

inline void flip_distinct_bits(std::uint8_t* b, std::size_t n, int k, std::mt19937_64& rng) {
  constexpr int kMaxFlips = 3;
  std::size_t done[kMaxFlips] = {};
  for (int f = 0; f < k && f < kMaxFlips; ++f) {
    std::size_t bit = 0;
    bool fresh = false;
    while (!fresh) {
      bit = rng() % (n * 8);
      fresh = true;
      for (int g = 0; g < f; ++g) fresh = fresh && done[g] != bit;
    }
    done[f] = bit;
    b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}

}  // namespace cathlab::rig
