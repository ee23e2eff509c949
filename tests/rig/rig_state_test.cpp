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

RigSample from_box(RigSample s, std::uint32_t uid, const Calibration& nominal) {
  s.device_uid = uid;
  s.nominal_mm_per_count = nominal.insertion.scale;
  s.nominal_rad_per_count = nominal.twist.scale;
  return s;
}

TEST(RigTracker, WithoutAFileTakesTheScalesOfTheBoxTheSamplesComeFrom) {
  const Calibration box_a = nominal_calibration(2000, 4096, 20.0);
  const Calibration box_b = nominal_calibration(1000, 4096, 20.0);
  RigTracker t;  // no file
  t.apply(from_box(sample(0, 0, 0), 0xa, box_a));
  t.apply(from_box(sample(1, 1996, 0), 0xa, box_a));
  EXPECT_NEAR(t.state().insertion.value, 62.706, 5e-4);
  EXPECT_EQ(t.calibration().insertion.scale, box_a.insertion.scale);
  EXPECT_EQ(t.problem(), "");
  // another box connects (new epoch): its scale, and the held 62.7 mm stays where it was
  t.apply(from_box(sample(0, 0, 0, 2), 0xb, box_b));
  EXPECT_EQ(t.calibration().insertion.scale, box_b.insertion.scale);
  EXPECT_NEAR(t.state().insertion.value, 62.706, box_b.insertion.scale);
  t.apply(from_box(sample(1, 1000, 0, 2), 0xb, box_b));
  EXPECT_NEAR(t.state().insertion.value, 62.706 + 62.832, box_b.insertion.scale);
}

TEST(RigTracker, RefusesAFileFromAnotherBoxUnlessForced) {
  const Calibration box = nominal_calibration(2000, 4096, 20.0);
  Calibration file = nominal_calibration(4096, 4096);
  file.source = CalibrationSource::kFile;
  file.origin = "cal.json";
  file.insertion.scale = 0.05;
  file.device_uid = 0x12345678;
  RigTracker refused(file);
  refused.apply(from_box(sample(0, 0, 0), 0x5100cafe, box));
  refused.apply(from_box(sample(1, 1996, 0), 0x5100cafe, box));
  EXPECT_NEAR(refused.state().insertion.value, 62.706, 5e-4);  // the box's nominal scale
  EXPECT_NE(refused.problem().find("not used"), std::string::npos) << refused.problem();
  EXPECT_NE(refused.problem().find("cal.json"), std::string::npos) << refused.problem();
  EXPECT_NE(refused.problem().find("12345678"), std::string::npos) << refused.problem();
  EXPECT_NE(refused.problem().find("5100cafe"), std::string::npos) << refused.problem();
  file.force = true;
  RigTracker forced(file);
  forced.apply(from_box(sample(0, 0, 0), 0x5100cafe, box));
  forced.apply(from_box(sample(1, 1000, 0), 0x5100cafe, box));
  EXPECT_DOUBLE_EQ(forced.state().insertion.value, 50.0);  // the file's scale
  EXPECT_NE(forced.problem().find("used anyway"), std::string::npos) << forced.problem();
  // the file's own box: used, no problem
  file.force = false;
  RigTracker own(file);
  own.apply(from_box(sample(0, 0, 0), 0x12345678, box));
  own.apply(from_box(sample(1, 1000, 0), 0x12345678, box));
  EXPECT_DOUBLE_EQ(own.state().insertion.value, 50.0);
  EXPECT_EQ(own.problem(), "");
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
