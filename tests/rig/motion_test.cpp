#include "cathlab/rig/motion.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace cathlab::rig {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_motion_script(text, "m.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(MotionScript, ParsesSegmentsAndPedals) {
  const auto s = parse_motion_script("# push in\n1.0 10 0\n0.5 -20 90 fc  # pull back, twist\n2 0 0 f\n");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[1].duration_s, 0.5);
  EXPECT_EQ(s[1].insertion_mm_per_s, -20.0);
  EXPECT_EQ(s[1].twist_deg_per_s, 90.0);
  EXPECT_EQ(s[1].inputs, static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_FLUORO |
                                                    cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST));
  EXPECT_EQ(s[2].inputs, static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_FLUORO));
}

TEST(MotionScript, ErrorsNameLineAndField) {
  EXPECT_NE(error_of("1 2 3\n0 1 1\n").find("m.txt:2: duration_s"), std::string::npos);
  EXPECT_NE(error_of("1 x 3\n").find("m.txt:1: insertion_mm_per_s: not a number"), std::string::npos);
  EXPECT_NE(error_of("1 2\n").find("m.txt:1: expected"), std::string::npos);
  EXPECT_NE(error_of("1 2 3 q\n").find("pedals"), std::string::npos);
  EXPECT_NE(error_of("# nothing\n").find("no motion"), std::string::npos);
}

TEST(ScriptMotion, IntegratesVelocitiesIntoCounts) {
  const double mm_per_count = 0.01;
  const double rad_per_count = std::numbers::pi / 1800.0;  // 0.1 degree per count
  ScriptMotion m(parse_motion_script("1 10 0\n2 -5 90\n"), mm_per_count, rad_per_count);
  MotionSample s;
  EXPECT_TRUE(m.at(500000, s));
  EXPECT_EQ(s.insertion_counts, 500);  // 5 mm
  EXPECT_TRUE(m.at(2000000, s));
  EXPECT_EQ(s.insertion_counts, 1000 - 500);  // 10 mm, then 1 s of -5 mm/s
  EXPECT_EQ(s.twist_counts, 900);            // 90 degrees
  EXPECT_FALSE(m.at(5000000, s));            // finished: holds the end position
  EXPECT_EQ(s.insertion_counts, 0);
  EXPECT_EQ(s.twist_counts, 1800);
  EXPECT_DOUBLE_EQ(m.duration_s(), 3.0);
}

TEST(ScriptMotion, LoopsContinueFromTheLapEnd) {
  ScriptMotion m(parse_motion_script("1 10 0\n"), 0.01, 0.001, /*loop=*/true);
  MotionSample s;
  EXPECT_TRUE(m.at(2500000, s));
  EXPECT_EQ(s.insertion_counts, 2500);  // 2.5 laps of +1000 counts, no jump back
}

TEST(RecordedMotion, PlaysBackUnwrappedCountsAtRecordedTimes) {
  std::vector<RigSample> rec(3);
  rec[0].t_us = 1000;
  rec[0].insertion = Counts(2147483600);
  rec[1].t_us = 2000;
  rec[1].insertion = count_add(Counts(2147483600), 100);  // wraps
  rec[2].t_us = 3000;
  rec[2].insertion = count_add(Counts(2147483600), 150);
  rec[2].twist = Counts(7);
  for (auto& r : rec) r.epoch = 1;
  RecordedMotion m(rec);
  MotionSample s;
  EXPECT_TRUE(m.at(0, s));
  EXPECT_EQ(s.insertion_counts, 0);
  EXPECT_TRUE(m.at(1500, s));
  EXPECT_EQ(s.insertion_counts, 100);
  EXPECT_FALSE(m.at(9000, s));
  EXPECT_EQ(s.insertion_counts, 150);
  EXPECT_EQ(s.twist_counts, 7);
}

}  // namespace
}  // namespace cathlab::rig
