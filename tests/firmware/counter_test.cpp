// counter: wrap-safe extension of 16- and 32-bit hardware counters into 32-bit counts
#include "cathlab_fw/counter.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "cathlab/units.hpp"

using cathlab::fw::counter_delta;
using cathlab::fw::CounterExtender;

TEST(CounterDelta, SixteenBitWrapsBothWays) {
  EXPECT_EQ(counter_delta(0xFFF0u, 0x0010u, 16), 0x20);    // up through 0xFFFF -> 0
  EXPECT_EQ(counter_delta(0x0010u, 0xFFF0u, 16), -0x20);   // down through 0 -> 0xFFFF
  EXPECT_EQ(counter_delta(0x1234u, 0x1234u, 16), 0);
  EXPECT_EQ(counter_delta(0u, 0x7FFFu, 16), 0x7FFF);       // largest forward step
  EXPECT_EQ(counter_delta(0u, 0x8000u, 16), -0x8000);      // half a turn reads as backward
  // upper bits of a 16-bit timer register are ignored
  EXPECT_EQ(counter_delta(0xABCD0005u, 0x00000003u, 16), -2);
}

TEST(CounterDelta, ThirtyTwoBitMatchesCountDelta) {
  const std::uint32_t pairs[][2] = {{0xFFFFFFF0u, 0x10u}, {0x10u, 0xFFFFFFF0u}, {0x7FFFFFFFu, 0x80000000u}, {5u, 5u}};
  for (const auto& p : pairs) {
    EXPECT_EQ(counter_delta(p[0], p[1], 32),
              cathlab::count_delta(cathlab::Counts(static_cast<std::int32_t>(p[0])),
                                   cathlab::Counts(static_cast<std::int32_t>(p[1]))));
  }
}

// a 16-bit counter followed through many wraps forward and back: the accumulated counts equal
// the true position for every step below half the counter range
TEST(CounterExtender, SixteenBitFollowsManyWrapsBothDirections) {
  CounterExtender c;
  std::int64_t truth = 0;
  c.reset(16, 0);
  const std::int32_t steps[] = {12000, 16000, -9000, 16383, -16383, 1, -1};
  for (int rep = 0; rep < 40; ++rep) {
    for (std::int32_t s : steps) {
      const std::int32_t step = rep < 20 ? s : -s;  // second half runs the same path backwards
      truth += step;
      const bool ok = c.update(static_cast<std::uint32_t>(truth) & 0xFFFFu);
      EXPECT_TRUE(ok) << "step " << step;
      ASSERT_EQ(c.counts(), static_cast<std::int32_t>(truth));
    }
  }
  // the path went out and came back: many wraps in each direction, net zero
  EXPECT_EQ(c.counts(), 0);
}

TEST(CounterExtender, ThirtyTwoBitAccumulationWrapsModTwoToThe32) {
  CounterExtender c;
  c.reset(32, 0x7FFFFF00u);
  EXPECT_TRUE(c.update(0x80000100u));  // +0x200 across the signed boundary of the hardware counter
  EXPECT_EQ(c.counts(), 0x200);
  // accumulate past INT32_MAX: the wire value wraps, count_delta on the host stays exact
  CounterExtender d;
  d.reset(32, 0);
  std::uint32_t raw = 0;
  cathlab::Counts prev(0);
  for (int i = 0; i < 300; ++i) {
    raw += 0x01000000u;  // 16.7 M counts per step (allowed for 32 bits)
    d.update(raw);
    const cathlab::Counts now(d.counts());
    EXPECT_EQ(cathlab::count_delta(prev, now), 0x01000000);
    prev = now;
  }
}

TEST(CounterExtender, ImplausibleJumpIsFlaggedButAccumulated) {
  CounterExtender c;
  c.reset(16, 100);
  EXPECT_TRUE(c.update(100 + 16383));
  EXPECT_FALSE(c.update(100 + 16383 + 16384));  // 2^14 counts in one period
  EXPECT_EQ(c.counts(), 16383 + 16384);
}

TEST(CounterExtender, ZeroKeepsTrackingAndIndexIsRelative) {
  CounterExtender c;
  c.reset(16, 0xFFF0u);
  c.update(0x0010u);  // +32 through the wrap
  EXPECT_EQ(c.counts(), 32);
  c.zero();
  EXPECT_EQ(c.counts(), 0);
  c.update(0x0000u);  // -16
  EXPECT_EQ(c.counts(), -16);
  // an index latched at raw 0xFFF8 (between the last reading 0x0000 and the next one)
  EXPECT_EQ(c.counts_at(0xFFF8u), -24);
  EXPECT_EQ(c.counts(), -16);  // counts_at does not move the accumulator
}
