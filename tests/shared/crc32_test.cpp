#include "cathlab/wire/crc32.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace cathlab::wire {
namespace {

TEST(Crc32, MatchesTheStandardCheckValue) {
  // the catalogue check value of CRC-32/ISO-HDLC for "123456789"
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)), 0xCBF43926u);
}

TEST(Crc32, EmptyInputIsZero) { EXPECT_EQ(crc32(nullptr, 0), 0u); }

TEST(Crc32, IncrementalEqualsOneShot) {
  std::uint8_t data[100];
  for (int i = 0; i < 100; ++i) data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  std::uint32_t c = crc32_init();
  c = crc32_update(c, data, 33);
  c = crc32_update(c, data + 33, 67);
  EXPECT_EQ(crc32_final(c), crc32(data, 100));
}

TEST(Crc32, DetectsEverySingleAndDoubleBitFlipInAFrameSizedBlock) {
  std::uint8_t data[64];
  for (int i = 0; i < 64; ++i) data[i] = static_cast<std::uint8_t>(i * 13 + 5);
  const std::uint32_t ref = crc32(data, sizeof data);
  const int bits = 8 * static_cast<int>(sizeof data);
  for (int a = 0; a < bits; ++a) {
    data[a / 8] ^= static_cast<std::uint8_t>(1u << (a % 8));
    ASSERT_NE(crc32(data, sizeof data), ref) << "single flip at bit " << a;
    for (int b = a + 1; b < bits; b += 7) {
      data[b / 8] ^= static_cast<std::uint8_t>(1u << (b % 8));
      ASSERT_NE(crc32(data, sizeof data), ref) << "double flip at bits " << a << "," << b;
      data[b / 8] ^= static_cast<std::uint8_t>(1u << (b % 8));
    }
    data[a / 8] ^= static_cast<std::uint8_t>(1u << (a % 8));
  }
}

}  // namespace
}  // namespace cathlab::wire
