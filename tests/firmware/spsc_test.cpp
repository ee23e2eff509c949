// spsc: the interrupt -> main loop queue keeps order, refuses when full, survives index wrap
#include "cathlab_fw/spsc.hpp"

#include <gtest/gtest.h>

#include <cstdint>

using cathlab::fw::Spsc;

TEST(Spsc, FifoOrderAndCapacity) {
  Spsc<std::uint32_t, 4> q;
  std::uint32_t v = 0;
  EXPECT_FALSE(q.pop(v));
  for (std::uint32_t i = 0; i < 4; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));  // full: the producer is told, nothing is overwritten
  EXPECT_EQ(q.size(), 4u);
  for (std::uint32_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_TRUE(q.empty());
}

TEST(Spsc, ManyLapsKeepOrder) {
  Spsc<std::uint32_t, 8> q;
  std::uint32_t next_in = 0, next_out = 0, v = 0;
  for (int round = 0; round < 10000; ++round) {
    for (int k = 0; k < 1 + round % 7; ++k)
      if (q.push(next_in)) ++next_in;
    for (int k = 0; k < 1 + (round * 3) % 5; ++k) {
      if (!q.pop(v)) break;
      ASSERT_EQ(v, next_out++);
    }
  }
  EXPECT_GT(next_out, 20000u);
}
