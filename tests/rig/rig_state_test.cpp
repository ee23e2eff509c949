// the consumer-side rig state: exact counts, wrap-safe, holds and re-zeroes without jumps
#include "cathlab/rig/rig_state.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace cathlab::rig {
namespace {

RigSample sample(std::uint32_t seq, std::int32_t ins, std::int32_t tw, std::uint32_t epoch = 1, std::uint32_t lost = 0) {
  RigSample s;
  s.seq = seq;
  s.insertion = Counts(ins);
  s.twist = Counts(tw);
  s.epoch = epoch;
  s.lost_before = lost;
  return s;
}

TEST(RigTracker, FirstSampleIsTheZero) {
  RigTracker t;
  t.apply(sample(0, 123456, -99));
  EXPECT_EQ(t.state().insertion_counts, 0);
  EXPECT_EQ(t.state().twist_counts, 0);
  t.apply(sample(1, 123466, -100));
  EXPECT_EQ(t.state().insertion_counts, 10);
  EXPECT_EQ(t.state().twist_counts, -1);
}

TEST(RigTracker, AccumulatesAcrossTheInt32Wrap) {
  RigTracker t;
  const std::int32_t top = std::numeric_limits<std::int32_t>::max() - 1000;
  t.apply(sample(0, top, 0));
  std::int64_t expect = 0;
  std::int32_t raw = top;
  for (int k = 1; k <= 10; ++k) {
    raw = count_add(Counts(raw), 400).raw;  // crosses INT32_MAX → INT32_MIN on the way
    expect += 400;
    t.apply(sample(static_cast<std::uint32_t>(k), raw, 0));
  }
  EXPECT_LT(raw, 0);
  EXPECT_EQ(t.state().insertion_counts, expect);
}

TEST(RigTracker, HoldsAcrossAnEpochChangeInsteadOfJumping) {
  RigTracker t;
  t.apply(sample(0, 0, 0, 1));
  t.apply(sample(1, 700, 30, 1));
  // reconnect: the device's counters are anything now
  t.apply(sample(0, -50000, 999, 2));
  EXPECT_EQ(t.state().insertion_counts, 700);
  EXPECT_EQ(t.state().twist_counts, 30);
  t.apply(sample(1, -49990, 1000, 2));
  EXPECT_EQ(t.state().insertion_counts, 710);
  EXPECT_EQ(t.state().twist_counts, 31);
  EXPECT_EQ(t.rezeros(), 1u);
}

TEST(RigTracker, AbsorbsImplausibleStepsButFollowsFastMotionAfterAGap) {
  TrackerConfig cfg;
  cfg.max_counts_per_sample = 100;
  RigTracker t(nominal_calibration(4096, 4096), cfg);
  t.apply(sample(0, 1000, 0));
  t.apply(sample(1, 1100, 0));  // at the limit: motion
  EXPECT_EQ(t.state().insertion_counts, 100);
  t.apply(sample(2, 0, 0));  // a device-side zero: not motion
  EXPECT_EQ(t.state().insertion_counts, 100);
  EXPECT_EQ(t.discontinuities(), 1u);
  t.apply(sample(13, 1000, 0, 1, 10));  // 10 frames lost: up to 1100 counts is plausible
  EXPECT_EQ(t.state().insertion_counts, 1100);
}

TEST(RigTracker, ConvertsThroughTheCalibrationWithDirection) {
  Calibration cal = nominal_calibration(4096, 4096);
  cal.insertion.scale = 0.02;
  cal.insertion.direction = -1;
  cal.twist.scale = 0.001;
  RigTracker t(cal);
  t.apply(sample(0, 0, 0));
  t.apply(sample(1, 500, 250));
  EXPECT_DOUBLE_EQ(t.state().insertion.value, -10.0);
  EXPECT_DOUBLE_EQ(t.state().twist.value, 0.25);
  t.zero();
  EXPECT_EQ(t.state().insertion.value, 0.0);
  t.apply(sample(2, 550, 250));
  EXPECT_DOUBLE_EQ(t.state().insertion.value, -1.0);
}

TEST(RigTracker, RejectsABadCalibration) {
  Calibration cal = nominal_calibration(4096, 4096);
  cal.twist.scale = -1.0;
  try {
    RigTracker t(cal);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("twist.scale"), std::string::npos);
  }
}

}  // namespace
}  // namespace cathlab::rig
