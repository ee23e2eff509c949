#include "cathlab/wire/sequence.hpp"

#include <gtest/gtest.h>

namespace cathlab::wire {
namespace {

TEST(Sequence, InOrderStreamHasNoGaps) {
  SeqTracker t;
  EXPECT_EQ(t.on_frame(10), SeqEvent::kFirst);
  for (std::uint32_t s = 11; s < 1000; ++s) ASSERT_EQ(t.on_frame(s), SeqEvent::kInOrder);
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.received(), 990u);
}

TEST(Sequence, GapsAreCountedWithTheirSize) {
  SeqTracker t;
  t.on_frame(0);
  t.on_frame(1);
  EXPECT_EQ(t.on_frame(5), SeqEvent::kGap);
  EXPECT_EQ(t.gap(), 3u);
  EXPECT_EQ(t.on_frame(6), SeqEvent::kInOrder);
  EXPECT_EQ(t.on_frame(8), SeqEvent::kGap);
  EXPECT_EQ(t.lost(), 4u);
  EXPECT_EQ(t.gaps(), 2u);
}

TEST(Sequence, WrapAt32BitsIsInOrder) {
  SeqTracker t;
  t.on_frame(0xFFFFFFFEu);
  EXPECT_EQ(t.on_frame(0xFFFFFFFFu), SeqEvent::kInOrder);
  EXPECT_EQ(t.on_frame(0u), SeqEvent::kInOrder);
  EXPECT_EQ(t.on_frame(2u), SeqEvent::kGap);
  EXPECT_EQ(t.lost(), 1u);
}

TEST(Sequence, DuplicateAndRestartAreNamed) {
  SeqTracker t;
  t.on_frame(100);
  EXPECT_EQ(t.on_frame(100), SeqEvent::kDuplicate);
  EXPECT_EQ(t.on_frame(0), SeqEvent::kBackward);  // device rebooted
  EXPECT_EQ(t.on_frame(1), SeqEvent::kInOrder);
  EXPECT_EQ(t.duplicates(), 1u);
  EXPECT_EQ(t.backward(), 1u);
  EXPECT_EQ(t.lost(), 0u);
}

}  // namespace
}  // namespace cathlab::wire
