// contrast — downstream-only filling, front arrival at length / velocity, washout decay.
#include "cathlab/render/contrast.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_scenes.hpp"

namespace cathlab::render {
namespace {

TEST(Contrast, InjectionInTrunkFillsOnlyDownstreamOfTheTip) {
  const Anatomy a = testing::y_tree();
  ContrastTransport ct(a, ContrastParams{});
  // tip in the trunk at z = -0.03: above the side branch (z = -0.04) and the vein (z = -0.05)
  ASSERT_TRUE(ct.start_injection(0.0, {0.0, 0.0, -0.03}));
  ct.update(1.0);
  const auto& trunk = a.vessels[0];
  for (int i = 0; i < static_cast<int>(trunk.centreline_m.size()); ++i) {
    if (trunk.centreline_m[i].z() < -0.03 - 1e-9) {
      EXPECT_EQ(ct.concentration(0, i), 0.0) << "upstream trunk " << i;
    }
    else EXPECT_GT(ct.concentration(0, i), 0.0) << "downstream trunk " << i;
  }
  for (int v : {1, 2}) {
    for (int i = 0; i < 11; ++i) EXPECT_GT(ct.concentration(v, i), 0.0) << "branch " << v;
  }
  for (int v : {3, 4}) {
    for (int i = 0; i < 9; ++i) EXPECT_EQ(ct.concentration(v, i), 0.0) << "vessel " << v;
  }
}

TEST(Contrast, FastBolusRefluxesUpstreamAndFillsBranchesThere) {
  // the flush-catheter rates of REFERENCES 5.2 (reflux 1.5 cm at 10 mL/s, 7 cm at 20 mL/s):
  // tip in the trunk at z = -0.03, side branch at -0.04, vein draining in at -0.05
  const Anatomy a = testing::y_tree();
  ContrastParams p;
  EXPECT_EQ(reflux_length_m(p, 7.2e-6), 0.0);  // a selective run: downstream only (test above)
  EXPECT_NEAR(reflux_length_m(p, 10e-6), 0.015, 1e-12);
  EXPECT_NEAR(reflux_length_m(p, 20e-6), 0.07, 1e-12);
  p.injection_rate_m3_s = 10e-6;  // 1.5 cm: to z = -0.045, past the side branch, short of the vein
  ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(0.0, {0.0, 0.0, -0.03}));
  ct.update(1.0);
  const auto& trunk = a.vessels[0];
  for (int i = 0; i < static_cast<int>(trunk.centreline_m.size()); ++i) {
    const double z = trunk.centreline_m[i].z();
    if (std::abs(z + 0.045) < 1e-6) continue;  // the sample at the reflux's end: either is right
    if (z > -0.045) {
      EXPECT_GT(ct.concentration(0, i), 0.0) << "trunk within the reflux, z " << z;
    }
    else EXPECT_EQ(ct.concentration(0, i), 0.0) << "trunk below the reflux, z " << z;
  }
  for (int i = 0; i < 9; ++i) EXPECT_GT(ct.concentration(3, i), 0.0) << "side branch " << i;
  for (int i = 0; i < 9; ++i) EXPECT_EQ(ct.concentration(4, i), 0.0) << "vein " << i;
  // the refluxed side branch fills later than the first sample downstream of the tip
  EXPECT_GT(ct.transit_time(3, 8), ct.transit_time(0, 7));
  // 20 mL/s: 7 cm, the whole trunk below the tip and into the vein against its flow
  p.injection_rate_m3_s = 20e-6;
  ContrastTransport fast(a, p);
  ASSERT_TRUE(fast.start_injection(0.0, {0.0, 0.0, -0.03}));
  fast.update(1.0);
  for (int i = 0; i < static_cast<int>(trunk.centreline_m.size()); ++i) EXPECT_GT(fast.concentration(0, i), 0.0) << i;
  EXPECT_GT(fast.concentration(4, 0), 0.0);  // the vein's junction end
}

TEST(Contrast, SideBranchInjectionStaysInTheSideBranch) {
  const Anatomy a = testing::y_tree();
  ContrastTransport ct(a, ContrastParams{});
  ASSERT_TRUE(ct.start_injection(0.0, {0.0101, 0.0, -0.0399}));  // near the side-branch origin
  ct.update(1.0);
  for (int v : {0, 1, 2, 4}) {
    for (int i = 0; i < static_cast<int>(a.vessels[v].centreline_m.size()); ++i) {
      EXPECT_EQ(ct.concentration(v, i), 0.0) << "vessel " << v << " sample " << i;
    }
  }
  EXPECT_GT(ct.concentration(3, 8), 0.0);
}

TEST(Contrast, DrainingVesselCarriesContrastIntoTheTrunk) {
  const Anatomy a = testing::y_tree();
  ContrastTransport ct(a, ContrastParams{});
  ASSERT_TRUE(ct.start_injection(0.0, {-0.03, 0.0, -0.0575}));  // in the vein, flowing to the trunk
  ct.update(1.5);
  EXPECT_GT(ct.concentration(4, 0), 0.0);  // its junction end
  EXPECT_GT(ct.concentration(0, 12), 0.0);  // the top of the trunk
  EXPECT_EQ(ct.concentration(0, 0), 0.0);   // below the junction
  EXPECT_EQ(ct.concentration(4, 8), 0.0);   // upstream of the tip in the vein
}

TEST(Contrast, FrontArrivesAtLengthOverVelocity) {
  const Anatomy a = testing::y_tree();
  ContrastParams p;
  ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(0.0, {0.0, 0.0, -0.06 + 1e-9}));  // at the trunk inlet
  // left branch tip: 0.06 m of trunk at 0.5 m/s + 0.05 m of branch at 0.4 m/s
  const double expect = 0.06 / 0.5 + std::hypot(0.03, 0.04) / 0.4;
  EXPECT_NEAR(ct.transit_time(1, 10), expect, 1e-6);
  ct.update(expect - 1e-3);
  EXPECT_EQ(ct.concentration(1, 10), 0.0);
  ct.update(expect + 0.05);
  EXPECT_GT(ct.concentration(1, 10), 0.0);
}

TEST(Contrast, BolusVolumeDurationAndExponentialWashout) {
  const Anatomy a = testing::y_tree();
  ContrastParams p;  // 9.9 mL at 7.2 mL/s
  ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(0.0, {0.0, 0.0, -0.05}));
  const double dur = p.bolus_volume_m3 / p.injection_rate_m3_s;
  EXPECT_TRUE(ct.injecting(dur - 0.01));
  EXPECT_FALSE(ct.injecting(dur + 0.01));
  EXPECT_NEAR(ct.volume_used_m3(10.0), p.bolus_volume_m3, 1e-15);
  EXPECT_NEAR(ct.volume_used_m3(0.5), 0.5 * p.injection_rate_m3_s, 1e-15);
  // after the tail passes a sample its concentration falls as exp(-dt / T_w)
  const double tau = ct.transit_time(0, 12);
  ct.update(tau + dur + 0.2);
  const double c1 = ct.concentration(0, 12);
  ct.update(tau + dur + 0.7);
  const double c2 = ct.concentration(0, 12);
  EXPECT_NEAR(c2 / c1, std::exp(-0.5 / p.washout_time_constant_s), 1e-9);
  // and once every sample is negligible the bolus is gone: exactly zero everywhere
  ct.update(tau + dur + 20.0 * p.washout_time_constant_s);
  EXPECT_EQ(ct.max_concentration(), 0.0);
  EXPECT_NEAR(ct.volume_used_m3(30.0), p.bolus_volume_m3, 1e-15);  // still counted
}

TEST(Contrast, EarlyReleaseShortensTheBolus) {
  const Anatomy a = testing::y_tree();
  ContrastParams p;
  ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(1.0, {0.0, 0.0, -0.05}));
  ct.stop_injection(1.4);
  EXPECT_NEAR(ct.volume_used_m3(5.0), 0.4 * p.injection_rate_m3_s, 1e-15);
}

TEST(Contrast, TipOutsideEveryLumenInjectsNothing) {
  const Anatomy a = testing::y_tree();
  ContrastTransport ct(a, ContrastParams{});
  EXPECT_FALSE(ct.start_injection(0.0, {0.05, 0.05, 0.05}));
  ct.update(1.0);
  EXPECT_EQ(ct.max_concentration(), 0.0);
  EXPECT_EQ(ct.volume_used_m3(1.0), 0.0);
}

TEST(Contrast, MixFractionFollowsInjectionAndBloodFlow) {
  const Anatomy a = testing::y_tree();
  ContrastParams p;
  ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(0.0, {0.0, 0.0, -0.03}));
  ct.update(5.0);  // long after the lag: plateau = c_mix (1 - exp(-D / T_w)) at end of bolus
  const double q_blood = p.mean_to_peak_flow * 0.5 * M_PI * 0.005 * 0.005;
  const double c_mix = p.injection_rate_m3_s / (p.injection_rate_m3_s + q_blood);
  ContrastTransport ct2(a, p);
  ct2.start_injection(0.0, {0.0, 0.0, -0.03});
  const double dur = p.bolus_volume_m3 / p.injection_rate_m3_s;
  const double tau = ct2.transit_time(0, 8);
  ct2.update(tau + dur);
  EXPECT_NEAR(ct2.concentration(0, 8), c_mix * (1.0 - std::exp(-dur / p.washout_time_constant_s)), 1e-9);
}

TEST(Contrast, KnownMeanFlowReplacesTheVelocityRule) {
  // the same injection into the trunk with the trunk's mean flow given: c_mix = Q / (Q + q)
  Anatomy a = testing::y_tree();
  ContrastParams p;
  const double q_rule = p.mean_to_peak_flow * 0.5 * M_PI * 0.005 * 0.005;
  a.vessels[0].mean_flow_m3_s = 0.25 * q_rule;  // a far more pulsatile vessel than the rule's
  const double dur = p.bolus_volume_m3 / p.injection_rate_m3_s;
  const double lag = 1.0 - std::exp(-dur / p.washout_time_constant_s);
  ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(0.0, {0.0, 0.0, -0.03}));
  ct.update(ct.transit_time(0, 8) + dur);
  const double c_mix = p.injection_rate_m3_s / (p.injection_rate_m3_s + 0.25 * q_rule);
  EXPECT_NEAR(ct.concentration(0, 8), c_mix * lag, 1e-9);
  // and denser than the rule would make it
  EXPECT_GT(ct.concentration(0, 8), p.injection_rate_m3_s / (p.injection_rate_m3_s + q_rule) * lag * 1.5);
  // unknown (0) or bad values
  a.vessels[1].mean_flow_m3_s = -1e-6;
  try {
    ContrastTransport bad(a, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vessels[1].mean_flow_m3_s"), std::string::npos) << e.what();
  }
  a.vessels[1].mean_flow_m3_s = std::nan("");
  EXPECT_THROW(ContrastTransport(a, p), std::invalid_argument);
}

TEST(Contrast, BadAnatomyNamesTheField) {
  Anatomy a = testing::y_tree();
  a.vessels[2].radius_m[4] = -1.0;
  try {
    ContrastTransport ct(a, ContrastParams{});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vessels[2].radius_m[4]"), std::string::npos) << e.what();
  }
  a = testing::y_tree();
  a.vessels[0].parent = 3;
  a.vessels[3].parent = 0;
  EXPECT_THROW(ContrastTransport(a, ContrastParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace cathlab::render
