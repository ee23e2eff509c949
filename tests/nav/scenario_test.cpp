// the paper's scenarios (Sec. 5, Figs. 4-7) on the Y-tube, and the arch navigation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cathlab/nav/engine.hpp"
#include "fixtures.hpp"

namespace cathlab::nav {
namespace {

using testing::scene;

// Y-tube (vessel builtin: 1 unit = 10 mm; trunk = 0, left (+x) = 1, right (-x) = 2)
constexpr double kUnit = 0.01;
constexpr int kLeft = 1, kRight = 2;
// the head's roll at the start: plane 0 bends towards +x, so 3.6 rad puts the lean and the curl
// on the right-hand side of the trunk (azimuth 206 deg); +2 rad brings them to 321 deg (left)
constexpr double kRoll0 = 3.6;
constexpr double kStart = 4.0 * kUnit;  // Fig. 4: head leaning on the trunk wall below the junction

Settings ytube_settings() {
  Settings s;
  s.wall_alpha = 1e8;
  s.head_region_m = 0.06;
  s.head_element_m = 1e-3;
  s.shaft_element_m = 2e-3;
  return s;
}

double azimuth(const rod::Vec3& p) { return std::atan2(p.y(), p.x()); }

// pushing alone in 0.25-unit steps never enters the left branch
TEST(YTube, PushingAloneStaysOutOfTheLeftBranch) {
  const Settings s = ytube_settings();
  Engine eng(scene(vessel::y_tube_scene()), testing::ytube_pigtail(), s);
  const StepReport& r0 = eng.reset(kStart, kRoll0);
  ASSERT_TRUE(r0.ok);
  EXPECT_GT(r0.contact_nodes, 0);  // Fig. 4: touching the tube
  for (int k = 0; k < 20; ++k) {
    const StepReport& r = eng.step(0.25 * kUnit, 0.0);
    ASSERT_TRUE(r.ok) << "step " << k;
    EXPECT_NE(r.tip_vessel, kLeft) << "step " << k << " inserted " << r.inserted_m;
    EXPECT_LE(r.max_penetration_m, s.max_penetration_m);
  }
  EXPECT_EQ(eng.tip_vessel(), kRight);
}

// retract 0.3 units, twist 2 rad, push: the catheter enters the left branch (Fig. 7)
TEST(YTube, RetractTwistPushEntersTheLeftBranch) {
  const Settings s = ytube_settings();
  Engine eng(scene(vessel::y_tube_scene()), testing::ytube_pigtail(), s);
  ASSERT_TRUE(eng.reset(kStart, kRoll0).ok);
  ASSERT_TRUE(eng.step(-0.3 * kUnit, 0.0).ok);
  ASSERT_TRUE(eng.step(0.0, 2.0).ok);
  int in_left = 0;
  for (int k = 0; k < 20; ++k) {
    const StepReport& r = eng.step(0.25 * kUnit, 0.0);
    ASSERT_TRUE(r.ok) << "step " << k;
    EXPECT_NE(r.tip_vessel, kRight) << "step " << k;
    EXPECT_LE(r.max_penetration_m, s.max_penetration_m);
    in_left += (r.tip_vessel == kLeft);
  }
  EXPECT_EQ(eng.tip_vessel(), kLeft);
  EXPECT_GT(in_left, 3);
}

double elastic_twist(const Engine& eng) {
  double t = 0.0;
  for (int e = eng.first_node(); e < eng.node_count() - 1; ++e) t += eng.element_twist(e);
  return t;
}

// twisting in 0.5 rad steps. In the trunk the tube is symmetric about the sheath axis and the
// wall frictionless, so the equilibrium is the rigid rotation: no torsion, and the head turns by
// exactly the applied twist. Where the head lies in the junction the branches resist its turn:
// the configuration carries torsion (twist field clearly above the trunk's round-off level)
// and the head no longer turns rigidly with the hub.
TEST(YTube, TwistProducesTorsionOnlyWhereConfined) {
  const Settings s = ytube_settings();
  Engine eng(scene(vessel::y_tube_scene()), testing::ytube_pigtail(), s);
  ASSERT_TRUE(eng.reset(kStart, kRoll0).ok);
  double trunk_noise = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double a0 = azimuth(eng.report().tip_W);
    ASSERT_TRUE(eng.step(0.0, 0.5).ok);
    double turned = azimuth(eng.report().tip_W) - a0;
    if (turned < -std::numbers::pi) turned += 2 * std::numbers::pi;
    EXPECT_NEAR(turned, 0.5, 1e-3);
    trunk_noise = std::max(trunk_noise, std::abs(elastic_twist(eng)));
  }
  EXPECT_LT(trunk_noise, 1e-5);

  ASSERT_TRUE(eng.reset(8.5 * kUnit, kRoll0).ok);  // head in the right branch at the junction
  double confined = 0.0, lag = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double a0 = azimuth(eng.report().tip_W);
    ASSERT_TRUE(eng.step(0.0, 0.5).ok);
    double turned = azimuth(eng.report().tip_W) - a0;
    if (turned < -std::numbers::pi) turned += 2 * std::numbers::pi;
    lag = std::max(lag, std::abs(turned - 0.5));
    confined = std::max(confined, std::abs(elastic_twist(eng)));
  }
  EXPECT_GT(confined, 100.0 * std::max(trunk_noise, 1e-6));
  EXPECT_GT(lag, 0.05);
}

}  // namespace
}  // namespace cathlab::nav
