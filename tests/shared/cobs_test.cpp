#include "cathlab/wire/cobs.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace cathlab::wire {
namespace {

std::vector<std::uint8_t> encode(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out(cobs_max_encoded(in.size()));
  CobsWriter w(out.data(), out.size());
  w.put(in.data(), in.size());
  const std::size_t n = w.finish();
  EXPECT_FALSE(w.overflowed());
  out.resize(n);
  return out;
}

std::vector<std::uint8_t> decode(const std::vector<std::uint8_t>& in, bool* ok = nullptr) {
  std::vector<std::uint8_t> out(in.size());
  const std::ptrdiff_t n = cobs_decode(in.data(), in.size(), out.data());
  if (ok) *ok = n >= 0;
  out.resize(n < 0 ? 0 : static_cast<std::size_t>(n));
  return out;
}

TEST(Cobs, KnownVectorsFromThePaper) {
  // Cheshire & Baker examples
  EXPECT_EQ(encode({0x00}), (std::vector<std::uint8_t>{0x01, 0x01}));
  EXPECT_EQ(encode({0x00, 0x00}), (std::vector<std::uint8_t>{0x01, 0x01, 0x01}));
  EXPECT_EQ(encode({0x11, 0x22, 0x00, 0x33}), (std::vector<std::uint8_t>{0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(encode({0x11, 0x00, 0x00, 0x00}), (std::vector<std::uint8_t>{0x02, 0x11, 0x01, 0x01, 0x01}));
  EXPECT_EQ(encode({}), (std::vector<std::uint8_t>{0x01}));
}

TEST(Cobs, EncodedBlockNeverContainsZero) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> in(rng() % 700);
    for (auto& b : in) b = static_cast<std::uint8_t>(rng() % 3 == 0 ? 0 : rng());
    const auto enc = encode(in);
    for (auto b : enc) ASSERT_NE(b, 0);
    ASSERT_LE(enc.size(), cobs_max_encoded(in.size()));
    bool ok = false;
    ASSERT_EQ(decode(enc, &ok), in);
    ASSERT_TRUE(ok);
  }
}

TEST(Cobs, RoundTripsAround254ByteBlockBoundaries) {
  for (std::size_t n : {253u, 254u, 255u, 508u, 509u}) {
    std::vector<std::uint8_t> in(n, 0x42);
    EXPECT_EQ(decode(encode(in)), in) << n;
    in.back() = 0;
    EXPECT_EQ(decode(encode(in)), in) << n;
  }
}

TEST(Cobs, RejectsZeroInsideBlockAndCodePastEnd) {
  bool ok = true;
  decode({0x03, 0x11, 0x00}, &ok);
  EXPECT_FALSE(ok);
  decode({0x05, 0x11, 0x22}, &ok);  // code promises 4 bytes, 2 follow
  EXPECT_FALSE(ok);
  decode({0x00}, &ok);
  EXPECT_FALSE(ok);
}

TEST(Cobs, WriterReportsOverflowInsteadOfWritingPastTheBuffer) {
  std::uint8_t out[8] = {};
  const std::uint8_t guard = 0xAA;
  std::uint8_t buf[9];
  buf[8] = guard;
  CobsWriter w(buf, 8);
  for (int i = 0; i < 20; ++i) w.put(static_cast<std::uint8_t>(i + 1));
  EXPECT_EQ(w.finish(), 0u);
  EXPECT_TRUE(w.overflowed());
  EXPECT_EQ(buf[8], guard);
  (void)out;
}

}  // namespace
}  // namespace cathlab::wire
