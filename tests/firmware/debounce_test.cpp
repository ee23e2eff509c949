// debounce: a level is accepted after max(2, ceil(5 ms / period)) equal samples
#include "cathlab_fw/debounce.hpp"

#include <gtest/gtest.h>

#include <cstdint>

using cathlab::fw::debounce_samples;
using cathlab::fw::Debouncer;

TEST(Debounce, WindowInSamplesAtEachRate) {
  EXPECT_EQ(debounce_samples(250), 20);    // 4 kHz
  EXPECT_EQ(debounce_samples(1000), 5);    // 1 kHz
  EXPECT_EQ(debounce_samples(333), 16);    // 3 kHz: 15 * 333 us < 5 ms
  EXPECT_EQ(debounce_samples(10000), 2);   // 100 Hz: never a single sample
  EXPECT_EQ(debounce_samples(0), 2);
}

TEST(Debounce, AcceptsAfterStableRunOnly) {
  Debouncer d;
  d.set_period(1000);  // 5 samples
  for (int i = 0; i < 4; ++i) EXPECT_EQ(d.update(1u), 0u) << i;
  EXPECT_EQ(d.update(1u), 1u);
  // release: same rule
  for (int i = 0; i < 4; ++i) EXPECT_EQ(d.update(0u), 1u);
  EXPECT_EQ(d.update(0u), 0u);
}

TEST(Debounce, BouncesShorterThanTheWindowNeverPass) {
  Debouncer d;
  d.set_period(250);  // 20 samples
  // a contact that chatters: 19 samples on, 1 off, repeated — never accepted
  for (int rep = 0; rep < 10; ++rep) {
    for (int i = 0; i < 19; ++i) EXPECT_EQ(d.update(2u), 0u);
    EXPECT_EQ(d.update(0u), 0u);
  }
  for (int i = 0; i < 19; ++i) d.update(2u);
  EXPECT_EQ(d.update(2u), 2u);
}

TEST(Debounce, InputsAreIndependent) {
  Debouncer d;
  d.set_period(10000);  // 2 samples
  EXPECT_EQ(d.update(1u), 0u);
  EXPECT_EQ(d.update(3u), 1u);  // bit 0 accepted, bit 1 has one sample
  EXPECT_EQ(d.update(2u), 3u);  // bit 1 accepted, bit 0 has one release sample
  EXPECT_EQ(d.update(2u), 2u);
}
