#include "cathlab/rig/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace cathlab::rig {
namespace {

TEST(SpscQueue, RoundsCapacityUpAndRefusesWhenFull) {
  SpscQueue<int> q(5);
  EXPECT_EQ(q.capacity(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));
  int v = -1;
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(q.pop(v));
}

TEST(SpscQueue, TwoThreadsSeeEveryItemInOrder) {
  constexpr std::uint64_t kN = 1'000'000;
  SpscQueue<std::uint64_t> q(64);  // small, so both sides keep hitting full / empty
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN; ++i) {
      while (!q.push(i * 2654435761u)) std::this_thread::yield();
    }
  });
  std::uint64_t bad = 0;
  for (std::uint64_t i = 0; i < kN; ++i) {
    std::uint64_t v = 0;
    while (!q.pop(v)) std::this_thread::yield();
    if (v != i * 2654435761u) ++bad;
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(q.size(), 0u);
}

}  // namespace
}  // namespace cathlab::rig
