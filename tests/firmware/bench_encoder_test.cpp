// bench_encoder: segments move linearly, back to back; index on stepping onto a multiple of cpr
#include "cathlab_fw/bench_encoder.hpp"

#include <gtest/gtest.h>

#include <cstdint>

using namespace cathlab::fw;

TEST(BenchEncoder, SegmentsRunLinearlyBackToBack) {
  BenchEncoder b;
  const std::uint32_t cpr[kAxes] = {0, 0};
  b.set_counts_per_rev(cpr);
  ASSERT_TRUE(b.push({{10, -7}, 4, 1u}));
  ASSERT_TRUE(b.push({{-3, 0}, 0, 2u}));
  const std::int32_t ins[] = {2, 5, 7, 10, 7, 7};  // trunc(10 k / 4), then -3 at once
  const std::int32_t tw[] = {-1, -3, -5, -7, -7, -7};
  const std::uint32_t in[] = {1, 1, 1, 1, 2, 2};
  for (int k = 0; k < 6; ++k) {
    b.advance();
    EXPECT_EQ(b.position(kInsertion), ins[k]) << k;
    EXPECT_EQ(b.position(kTwist), tw[k]) << k;
    EXPECT_EQ(b.inputs(), in[k]) << k;
  }
  EXPECT_FALSE(b.busy());
}

TEST(BenchEncoder, RawIsSixteenBitsOfThePosition) {
  BenchEncoder b;
  ASSERT_TRUE(b.push({{-5, 70000}, 0, 0}));
  b.advance();
  EXPECT_EQ(b.raw(kInsertion), 0xFFFBu);
  EXPECT_EQ(b.raw(kTwist), 70000u & 0xFFFFu);
}

TEST(BenchEncoder, IndexFiresWhenSteppingOntoAMultiple) {
  BenchEncoder b;
  const std::uint32_t cpr[kAxes] = {100, 0};
  b.set_counts_per_rev(cpr);
  std::uint32_t raw = 0;
  ASSERT_TRUE(b.push({{99, 0}, 0, 0}));   // 0 -> 99: nothing (start position excluded)
  ASSERT_TRUE(b.push({{1, 0}, 0, 0}));    // 99 -> 100: index at 100
  ASSERT_TRUE(b.push({{250, 0}, 0, 0}));  // 100 -> 350: last one reached is 300
  ASSERT_TRUE(b.push({{-351, 0}, 0, 0})); // 350 -> -1: moving down, last reached is 0
  ASSERT_TRUE(b.push({{-99, 0}, 0, 0}));  // -1 -> -100: index at -100
  b.advance();
  EXPECT_FALSE(b.take_index(kInsertion, &raw));
  b.advance();
  ASSERT_TRUE(b.take_index(kInsertion, &raw));
  EXPECT_EQ(raw, 100u);
  EXPECT_FALSE(b.take_index(kInsertion, &raw));  // taken once
  b.advance();
  ASSERT_TRUE(b.take_index(kInsertion, &raw));
  EXPECT_EQ(raw, 300u);
  b.advance();
  ASSERT_TRUE(b.take_index(kInsertion, &raw));
  EXPECT_EQ(raw, 0u);
  b.advance();
  ASSERT_TRUE(b.take_index(kInsertion, &raw));
  EXPECT_EQ(raw, static_cast<std::uint32_t>(-100) & 0xFFFFu);
  EXPECT_FALSE(b.take_index(kTwist, &raw));  // cpr 0: no index on twist
}

TEST(BenchEncoder, QueueIsBounded) {
  BenchEncoder b;
  for (std::uint32_t i = 0; i < BenchEncoder::kQueue; ++i) EXPECT_TRUE(b.push({{1, 1}, 1, 0}));
  EXPECT_FALSE(b.push({{1, 1}, 1, 0}));
}
