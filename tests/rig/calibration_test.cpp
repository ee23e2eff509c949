// calibration maths against synthetic passes with known scale, noise, slip and direction.
// Tolerances come from the noise model: a pass of c counts with count noise sigma has a
// relative error sigma/c, the mean of n passes sigma/(c*sqrt(n)).
#include "cathlab/rig/calibration.hpp"

#include "cathlab/rig/box.hpp"
#include "rig_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace cathlab::rig {
namespace {

struct Synth {
  double scale;         // true mm/count
  int direction;        // true sign of counts for positive motion
  double sigma_counts;  // count noise per pass
  std::uint64_t seed;
};

// pass i loses slip[i] of its counts (a slipping wheel only under-counts)
std::vector<CalibrationPass> passes(const Synth& s, double length, const std::vector<double>& slip) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> noise(0.0, s.sigma_counts);
  std::vector<CalibrationPass> out;
  for (const double sl : slip) {
    const double c = length / s.scale * (1.0 - sl) + noise(rng);
    out.push_back({s.direction * std::llround(c), length});
  }
  return out;
}

constexpr double kScale = 0.0153398;  // pi * 20 mm / 4096

TEST(CalibrationFit, RecoversScaleAndDirectionFromCleanNoisyPasses) {
  const Synth s{kScale, -1, 3.0, 1};
  const auto p = passes(s, 100.0, std::vector<double>(5, 0.0));
  const AxisFit f = fit_axis(p);
  ASSERT_TRUE(f.ok);
  EXPECT_FALSE(f.bad) << (f.reasons.empty() ? "" : f.reasons[0]);
  EXPECT_EQ(f.cal.direction, -1);
  const double c = 100.0 / kScale;
  const double tol = 5.0 * s.sigma_counts / (c * std::sqrt(5.0)) + 0.5 / c;  // noise + rounding
  EXPECT_NEAR(f.cal.scale / kScale, 1.0, tol);
  EXPECT_LT(f.cal.slip, 6.0 * s.sigma_counts / c);  // range of 5 normals is < 6 sigma
  EXPECT_EQ(f.cal.passes, 5);
}

TEST(CalibrationFit, EstimatorErrorMatchesTheNoiseModel) {
  // 400 independent calibrations: the scale error has the predicted spread and no bias
  const double c = 100.0 / kScale;
  const double sigma = 20.0;
  const int n = 5;
  const double predicted = sigma / (c * std::sqrt(n));
  double sum = 0.0;
  double sum2 = 0.0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const AxisFit f = fit_axis(passes({kScale, 1, sigma, 100u + static_cast<std::uint64_t>(t)}, 100.0,
                                      std::vector<double>(n, 0.0)));
    const double e = f.cal.scale / kScale - 1.0;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / trials;
  const double rms = std::sqrt(sum2 / trials);
  EXPECT_LT(std::fabs(mean), 4.0 * predicted / std::sqrt(trials));
  // the rms of 400 samples is within ±15 % of sigma with overwhelming probability (±4 sd of 1/sqrt(2*400))
  EXPECT_NEAR(rms / predicted, 1.0, 0.15);
}

TEST(CalibrationFit, MeasuresSlipAndFlagsASlippingWheel) {
  const std::vector<double> slip = {0.0, 0.01, 0.035, 0.005, 0.02};
  const Synth s{kScale, 1, 2.0, 7};
  const AxisFit f = fit_axis(passes(s, 100.0, slip));
  ASSERT_TRUE(f.ok);
  const double c = 100.0 / kScale;
  // true spread 1 - 0.965/1.0 = 3.5 %; noise moves each pass by sigma/c
  EXPECT_NEAR(f.cal.slip, 0.035, 4.0 * s.sigma_counts / c);
  EXPECT_TRUE(f.bad);
  bool named = false;
  for (const auto& r : f.reasons) named = named || r.find("slip") != std::string::npos;
  EXPECT_TRUE(named);
  // the scale absorbs the mean slip (ratio estimator): k = k_true / (1 - mean slip)
  double mean_slip = 0.0;
  for (const double v : slip) mean_slip += v / static_cast<double>(slip.size());
  EXPECT_NEAR(f.cal.scale, kScale / (1.0 - mean_slip), kScale * 4.0 * s.sigma_counts / c);
}

TEST(CalibrationFit, SmallSlipPasses) {
  const AxisFit f = fit_axis(passes({kScale, 1, 2.0, 9}, 100.0, {0.0, 0.002, 0.004, 0.001, 0.003}));
  ASSERT_TRUE(f.ok);
  EXPECT_FALSE(f.bad);
  EXPECT_NEAR(f.cal.slip, 0.004, 4.0 * 2.0 / (100.0 / kScale));
}

TEST(CalibrationFit, RepeatabilityTracksEncoderNoiseAndFlagsANoisyOne) {
  const double c = 100.0 / kScale;
  const double sigma = 0.02 * c;  // 2 % per pass
  const int n = 20;
  const AxisFit f = fit_axis(passes({kScale, 1, sigma, 3}, 100.0, std::vector<double>(n, 0.0)));
  ASSERT_TRUE(f.ok);
  // sample std of 20 normals: relative sd 1/sqrt(2*19) ≈ 16 %; allow 4 sd
  EXPECT_NEAR(f.cal.repeatability / 0.02, 1.0, 4.0 / std::sqrt(2.0 * (n - 1)));
  EXPECT_TRUE(f.bad);
}

TEST(CalibrationFit, TwistFromFullHubTurns) {
  const double rad_per_count = 2.0 * std::numbers::pi / 2048.0;
  std::vector<CalibrationPass> p;
  for (int turns : {3, 5, 4, 5}) {
    p.push_back({static_cast<std::int64_t>(turns) * 2048 + (turns % 2 == 0 ? 1 : -1), 2.0 * std::numbers::pi * turns});
  }
  const AxisFit f = fit_axis(p, {}, 2.0 * std::numbers::pi / 2048.0, "rad");
  ASSERT_TRUE(f.ok);
  EXPECT_FALSE(f.bad);
  EXPECT_NEAR(f.cal.scale / rad_per_count, 1.0, 1.0 / (3 * 2048.0));  // ±1 count on the shortest pass
  EXPECT_EQ(f.cal.direction, 1);
}

TEST(CalibrationFit, FlagsMixedDirectionsFewCountsAndAWrongNominal) {
  {
    std::vector<CalibrationPass> p = {{6500, 100.0}, {-6510, 100.0}, {6490, 100.0}};
    const AxisFit f = fit_axis(p);
    EXPECT_TRUE(f.bad);
    EXPECT_NE(f.reasons.at(0).find("direction"), std::string::npos);
  }
  {
    std::vector<CalibrationPass> p = {{50, 100.0}, {51, 100.0}, {50, 100.0}};
    const AxisFit f = fit_axis(p);
    EXPECT_TRUE(f.bad);
    EXPECT_NE(f.reasons.at(0).find("only 50 counts"), std::string::npos);
  }
  {
    std::vector<CalibrationPass> p = {{6519, 100.0}, {6520, 100.0}, {6521, 100.0}};
    EXPECT_FALSE(fit_axis(p, {}, kScale).bad);
    const AxisFit f = fit_axis(p, {}, 2.0 * kScale);  // e.g. a 40 mm wheel assumed
    EXPECT_TRUE(f.bad);
    EXPECT_NE(f.reasons.at(0).find("nominal"), std::string::npos);
  }
  {
    std::vector<CalibrationPass> p = {{6519, 100.0}, {6520, 100.0}};
    const AxisFit f = fit_axis(p);
    EXPECT_TRUE(f.bad);
    EXPECT_NE(f.reasons.at(0).find("only 2 passes"), std::string::npos);
  }
}

TEST(CalibrationFit, BadInputIsNotAFit) {
  EXPECT_FALSE(fit_axis({}).ok);
  const AxisFit zero = fit_axis({{6500, 100.0}, {0, 100.0}});
  EXPECT_FALSE(zero.ok);
  EXPECT_NE(zero.reasons.at(0).find("pass 2"), std::string::npos);
  const AxisFit nan = fit_axis({{6500, std::nan("")}});
  EXPECT_FALSE(nan.ok);
  EXPECT_FALSE(fit_axis({{6500, 0.0}}).ok);
}

TEST(CalibrationNominal, FollowsTheGeometry) {
  const Calibration c = nominal_calibration(4096, 1024, 20.0);
  EXPECT_DOUBLE_EQ(c.insertion.scale, std::numbers::pi * 20.0 / 4096.0);
  EXPECT_DOUBLE_EQ(c.twist.scale, 2.0 * std::numbers::pi / 1024.0);
  EXPECT_NO_THROW(validate(c));
}

wire::DeviceInfo qemu_like_info() {
  wire::DeviceInfo info = test::qemu_like_info();
  info.twist_encoder_teeth = 20;  // geared: one encoder rev is half a hub turn
  return info;
}

TEST(CalibrationNominal, ComesFromTheDeviceInfo) {
  const Calibration c = nominal_calibration(qemu_like_info());
  // 1996 counts of a 2000-count encoder on a 20 mm wheel: 1996/2000 · π · 20 mm
  EXPECT_NEAR(c.insertion_mm(1996).value, 62.706, 5e-4);
  // 40-tooth sleeve, 20-tooth encoder pulley: one encoder rev is half a hub turn
  EXPECT_DOUBLE_EQ(c.twist.scale, 2.0 * std::numbers::pi / 4096.0 * 0.5);
  EXPECT_EQ(c.source, CalibrationSource::kNominal);
  EXPECT_EQ(c.device_uid, 0x0badf00du);
  EXPECT_TRUE(c.fallback.empty()) << c.fallback;
  const std::string d = describe_calibration(c);
  EXPECT_NE(d.find("nominal from DeviceInfo of qemu-netduino2 uid 0badf00d"), std::string::npos) << d;
  EXPECT_NE(d.find("0.031416 mm/count"), std::string::npos) << d;
}

TEST(CalibrationNominal, FieldsAnOldFirmwareDoesNotReportComeFromTheBoxDesignAndAreNamed) {
  wire::DeviceInfo info = qemu_like_info();
  info.insertion_wheel_diameter_um = 0;
  info.twist_sleeve_teeth = 0;
  info.twist_encoder_teeth = 0;
  const Calibration c = nominal_calibration(info);
  EXPECT_DOUBLE_EQ(c.insertion.scale, std::numbers::pi * (box::kInsertionWheelDiameterUm / 1000.0) / 2000.0);
  EXPECT_DOUBLE_EQ(c.twist.scale, 2.0 * std::numbers::pi / 4096.0 *
                                      (static_cast<double>(box::kTwistEncoderTeeth) / box::kTwistSleeveTeeth));
  EXPECT_NE(c.fallback.find("wheel diameter"), std::string::npos) << c.fallback;
  EXPECT_NE(c.fallback.find("twist pulleys"), std::string::npos) << c.fallback;
  EXPECT_EQ(c.fallback.find("counts per rev"), std::string::npos) << c.fallback;
  EXPECT_NE(describe_calibration(c).find("from the box design"), std::string::npos);
}

TEST(CalibrationProblem, AFlaggedFileOrOneFromAnotherBoxIsNamedWithTheOverride) {
  Calibration c = nominal_calibration(qemu_like_info());
  EXPECT_EQ(calibration_problem(c, 0x12345678), "");  // nominal follows the box: never a problem
  c.source = CalibrationSource::kFile;
  c.origin = "cal.json";
  c.device_uid = 0x0badf00d;
  EXPECT_EQ(calibration_problem(c, 0x0badf00d), "");
  EXPECT_EQ(calibration_problem(c, 0), "");  // box not known yet
  const std::string other = calibration_problem(c, 0x12345678);
  EXPECT_NE(other.find("cal.json"), std::string::npos) << other;
  EXPECT_NE(other.find("0badf00d"), std::string::npos) << other;
  EXPECT_NE(other.find("12345678"), std::string::npos) << other;
  EXPECT_NE(other.find("--force-calibration"), std::string::npos) << other;
  c.flagged_bad = true;
  const std::string bad = calibration_problem(c, 0);
  EXPECT_NE(bad.find("cal.json was flagged bad"), std::string::npos) << bad;
  EXPECT_NE(describe_calibration(c).find("FLAGGED BAD"), std::string::npos);
}

}  // namespace
}  // namespace cathlab::rig
