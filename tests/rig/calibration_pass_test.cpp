// the guided calibration's pass logic: stillness before a count is read, implausible passes
#include "cathlab/rig/calibration_pass.hpp"

#include <gtest/gtest.h>

namespace cathlab::rig {
namespace {

constexpr std::int64_t kMs = 1000000;

TEST(StillnessDetector, NeedsTheCountToHoldWhileSamplesArrive) {
  StillnessDetector d(300, 10);
  EXPECT_FALSE(d.feed(0, 100, 0));
  EXPECT_FALSE(d.feed(200 * kMs, 100, 200));
  EXPECT_TRUE(d.feed(300 * kMs, 100, 300));
  // motion restarts the wait
  EXPECT_FALSE(d.feed(310 * kMs, 101, 310));
  EXPECT_FALSE(d.feed(600 * kMs, 101, 600));
  EXPECT_TRUE(d.feed(610 * kMs, 101, 610));
  // no samples is no data, not stillness
  d.reset();
  EXPECT_FALSE(d.feed(1000 * kMs, 101, 610));
  EXPECT_FALSE(d.feed(2000 * kMs, 101, 612));
  EXPECT_TRUE(d.feed(2001 * kMs, 101, 620));
}

TEST(JudgePass, RejectsZeroShortLongAndBackwardPassesWithAReason) {
  const double expect = 6500.0;
  EXPECT_TRUE(judge_pass(6480, expect, {}).accepted);
  EXPECT_TRUE(judge_pass(-6480, expect, {}).accepted);  // the first pass sets the direction
  const PassVerdict zero = judge_pass(0, expect, {});
  EXPECT_FALSE(zero.accepted);
  EXPECT_NE(zero.reason.find("no counts"), std::string::npos);
  // motion started before the start count was read: most of the pass is missing
  const PassVerdict early = judge_pass(900, expect, {{6480, 100.0}});
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.reason.find("started before the start was read"), std::string::npos) << early.reason;
  EXPECT_FALSE(judge_pass(14000, expect, {}).accepted);
  const PassVerdict back = judge_pass(-6490, expect, {{6480, 100.0}, {6470, 100.0}});
  EXPECT_FALSE(back.accepted);
  EXPECT_NE(back.reason.find("other way round from the 2 pass(es)"), std::string::npos) << back.reason;
  EXPECT_TRUE(judge_pass(-6490, expect, {{-6480, 100.0}}).accepted);
}

}  // namespace
}  // namespace cathlab::rig
