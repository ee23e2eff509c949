// the index (Z) checker: pulses per axis, latched counts, the once-per-revolution grid
#include "cathlab/rig/index_check.hpp"

#include <gtest/gtest.h>

#include "cathlab/rig/sim_rig.hpp"
#include "rig.pb.h"
#include "rig_test_util.hpp"

namespace cathlab::rig {
namespace {

RigSample pulse(std::int32_t insertion_latch, std::int32_t twist_latch, std::uint32_t bits, std::uint32_t epoch = 1) {
  RigSample s;
  s.epoch = epoch;
  s.inputs = bits;
  s.insertion_index = Counts(insertion_latch);
  s.twist_index = Counts(twist_latch);
  return s;
}

constexpr std::uint32_t kIns = cathlab_rig_InputBit_INPUT_INSERTION_INDEX;
constexpr std::uint32_t kTw = cathlab_rig_InputBit_INPUT_TWIST_INDEX;

TEST(IndexChecker, CountsPulsesAndKeepsTheLatchedCountOnTheGrid) {
  IndexChecker c({2000, 4096, 2});
  c.apply(pulse(0, 0, 0));  // no pulse
  EXPECT_EQ(c.insertion().pulses, 0u);
  c.apply(pulse(150, 0, kIns));
  c.apply(pulse(2150, 0, kIns));
  c.apply(pulse(-3850, 4096 * 3 + 1, kIns | kTw));  // backwards 3 revs; twist 1 count off (within ±2)
  c.apply(pulse(-3850, 4096 * 3 + 1, 0));           // the latch stays, the bit is gone: not a pulse
  EXPECT_EQ(c.insertion().pulses, 3u);
  EXPECT_EQ(c.insertion().last_latched, -3850);
  EXPECT_EQ(c.insertion().violations, 0u);
  EXPECT_EQ(c.insertion().spread_counts, 0);
  EXPECT_EQ(c.twist().pulses, 1u);
  c.apply(pulse(0, 4096 * 5 + 3, kTw));  // 2 counts off the first twist latch: fine
  EXPECT_EQ(c.twist().violations, 0u);
  EXPECT_EQ(c.twist().spread_counts, 2);
  c.apply(pulse(2150 + 17, 0, kIns));  // 17 counts off: a violation
  EXPECT_EQ(c.insertion().violations, 1u);
  EXPECT_EQ(c.insertion().last_violation_offset, 17);
  EXPECT_NE(describe_index(c.insertion(), 2000).find("1 OFF the grid of 2000 counts/rev (last off by 17"),
            std::string::npos)
      << describe_index(c.insertion(), 2000);
  c.apply(pulse(150 - 1990, 0, kIns));  // a revolution back and 10 counts on: offset +10, not -1990
  EXPECT_EQ(c.insertion().last_violation_offset, 10);
  EXPECT_EQ(c.insertion().violations, 2u);
}

TEST(IndexChecker, ANewEpochStartsANewGridAndTheWrapIsSafe) {
  IndexChecker c({4096, 4096, 2});
  c.apply(pulse(2147483000, 0, kIns));
  c.apply(pulse(static_cast<std::int32_t>(2147483000u + 4096u * 2), 0, kIns));  // across INT32_MAX
  EXPECT_EQ(c.insertion().violations, 0u);
  c.apply(pulse(77, 0, kIns, 2));  // the device restarted: its counters did too
  EXPECT_EQ(c.insertion().violations, 0u);
  c.apply(pulse(77 + 4096, 0, kIns, 2));
  EXPECT_EQ(c.insertion().violations, 0u);
  EXPECT_EQ(c.insertion().pulses, 4u);
}

TEST(IndexChecker, APassSeesOnePulsePerRevolution) {
  IndexAxisStats before, after;
  before.pulses = 3;
  after.pulses = 8;
  EXPECT_EQ(check_index_pass(before, after, 5 * 4096, 4096), "");
  EXPECT_EQ(check_index_pass(before, after, -5 * 4096 - 100, 4096), "");  // 5.02 revs: 5 or 6
  after.pulses = 6;
  const std::string few = check_index_pass(before, after, 5 * 4096, 4096);
  EXPECT_NE(few.find("3 index pulses for 20480 counts (5 expected"), std::string::npos) << few;
  after.pulses = 8;
  after.violations = 2;
  after.last_violation_offset = -40;
  EXPECT_NE(check_index_pass(before, after, 5 * 4096, 4096).find("2 pulses off the grid (last by -40"),
            std::string::npos);
}

TEST(IndexChecker, TheSimulatedBoxsPulsesAreOncePerRevolutionOnTheGrid) {
  SimRigConfig sc;
  sc.device.twist_counts_per_rev = 1000;
  test::SimLink rig(sc);
  SimRig& sim = rig.sim;
  Link& link = rig.link;
  IndexChecker c({4096, 1000, 2});
  RigSample s;
  std::int64_t twist0 = 0;
  bool have0 = false;
  ASSERT_TRUE(test::wait_until([&] {
    while (link.pop(s)) {
      if (!have0) twist0 = s.twist.raw;
      have0 = true;
      c.apply(s);
    }
    return have0;
  }));
  sim.step(0, 7 * 1000 + 300, 400);  // 7.3 revolutions
  ASSERT_TRUE(test::wait_until([&] {
    while (link.pop(s)) c.apply(s);
    return count_delta(Counts(static_cast<std::int32_t>(twist0)), s.twist) == 7300;
  }));
  EXPECT_EQ(c.twist().pulses, 7u);  // from 0: crosses 1000, ..., 7000
  EXPECT_EQ(c.twist().last_latched, 7000);
  EXPECT_EQ(c.twist().violations, 0u);
  EXPECT_EQ(c.insertion().pulses, 0u);
}

}  // namespace
}  // namespace cathlab::rig
