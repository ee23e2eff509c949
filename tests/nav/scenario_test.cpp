// the paper's scenarios (Sec. 5, Figs. 4-7) on the Y-tube, and the arch navigation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "cathlab/nav/engine.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "arch_reach.hpp"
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

using testing::ytube_settings;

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
  // "no torsion": 2e-4 of the applied 0.5 rad and 10x below the azimuth check above. What is
  // left is the relaxation's stopping rule (1e-5 N), not round-off: measured 1.0e-6 rad with
  // re-solved positions from the first Newton iteration, 1.5e-5 rad with two plain iterations
  // first (the default); the confined case below carries 0.022 rad
  EXPECT_LT(trunk_noise, 1e-4);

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
  std::printf("trunk twist %.3g rad, confined %.3g rad, lag %.3g rad\n", trunk_noise, confined, lag);
  EXPECT_GT(confined, 100.0 * std::max(trunk_noise, 1e-6));
  EXPECT_GT(lag, 0.05);
}

}  // namespace
}  // namespace cathlab::nav

namespace cathlab::nav {
namespace {

// Arch (builtin aortic_arch_I, default settings, the library's wide-curve 5 F Cobra `cobra_c3`,
// measured when it was `cobra_c2`): from the right femoral sheath, push in 5 mm steps up the
// iliac, abdominal and descending aorta, twist 3 rad to turn the head towards the arch's outer
// wall, push on in 2 mm steps: the tip follows the access path vessel by vessel, crosses the arch
// and enters a supra-aortic branch and engages it: 10 mm more push leave the tip in that branch,
// past the ostium by more than the branch's radius and at least 5 mm deeper than at entry (it
// follows the branch, not buckles back into the arch); no step ever leaves the catheter more than
// 0.1 mm outside the wall.
// Which of the three branches is not asserted: the wall is frictionless, so near a ridge between
// two ostia the branch is set by the solver's path (measured: the brachiocephalic trunk with a
// 120 mm fine head region, the left common carotid with 40 mm). A specific branch by a specific
// manoeuvre is asserted over a window of the manoeuvre in arch_cobra_test.cpp.
TEST(Arch, CobraFromFemoralEntersASupraAorticBranch) {
  auto sc = testing::scene(vessel::aortic_arch_scene(vessel::ArchType::I));
  const Settings s;
  Engine eng(sc, navio::load_catheter("cobra_c3"), s);
  ASSERT_TRUE(eng.reset(0.02, 0.0).ok);
  const std::vector<std::string> path = {"right_common_femoral", "right_external_iliac", "right_common_iliac",
                                         "abdominal_aorta",      "descending_aorta",     "aortic_arch"};
  size_t at = 0;
  double worst = -1.0;
  auto check = [&](const StepReport& r) {
    ASSERT_TRUE(r.ok) << "inserted " << r.inserted_m;
    worst = std::max(worst, r.max_penetration_m);
    const std::string v = r.tip_vessel >= 0 ? sc->tree.vessel(r.tip_vessel).name : "-";
    // the tip moves along the path, never back to an earlier vessel or off it
    if (at + 1 < path.size() && v == path[at + 1]) ++at;
    if (at + 1 == path.size() && v != path[at]) return;  // past the arch: a branch, checked below
    EXPECT_EQ(v, path[at]) << "inserted " << r.inserted_m;
  };
  while (eng.inserted_m() < 0.46 - 1e-9) check(eng.step(5e-3, 0.0));
  check(eng.step(0.0, 3.0));
  std::string branch;
  while (eng.inserted_m() < 0.56 - 1e-9 && branch.empty()) {
    const StepReport& r = eng.step(2e-3, 0.0);
    check(r);
    const std::string v = r.tip_vessel >= 0 ? sc->tree.vessel(r.tip_vessel).name : "-";
    if (v == "brachiocephalic_trunk" || v == "left_common_carotid" || v == "left_subclavian") branch = v;
  }
  EXPECT_EQ(at + 1, path.size());
  ASSERT_FALSE(branch.empty()) << "no supra-aortic branch by 560 mm";
  const int b = sc->tree.find(branch);
  const double s_ost = testing::ostium_s(sc->tree, b);
  const double entry = testing::depth_past_ostium(sc->tree, b, s_ost, eng.report().tip_W);
  for (int k = 0; k < 5; ++k) {
    const StepReport& r = eng.step(2e-3, 0.0);
    ASSERT_TRUE(r.ok) << "inserted " << r.inserted_m;
    worst = std::max(worst, r.max_penetration_m);
  }
  const double depth = testing::depth_past_ostium(sc->tree, b, s_ost, eng.report().tip_W);
  std::printf("entered %s %.1f mm past its ostium, %.1f mm 10 mm later, worst penetration %.4f mm\n", branch.c_str(),
              entry * 1e3, depth * 1e3, worst * 1e3);
  EXPECT_EQ(eng.tip_vessel(), b) << branch;
  EXPECT_GT(depth, sc->tree.vessel(b).r_max_m) << branch;
  EXPECT_GT(depth - entry, 5e-3) << branch;
  EXPECT_LE(worst, s.max_penetration_m);
}

}  // namespace
}  // namespace cathlab::nav

namespace cathlab::nav {
namespace {

// Arch: the library's 5 F Berenstein (single 40 deg distal angle), head rolled towards the
// arch's outer wall (twist 0 points it +x), pushed from the femoral sheath rides the outer wall
// over the top of the descending aorta and enters the left subclavian, then follows it.
TEST(Arch, BerensteinFromFemoralReachesTheLeftSubclavian) {
  auto sc = testing::scene(vessel::aortic_arch_scene(vessel::ArchType::I));
  const Settings s;
  Engine eng(sc, navio::load_catheter("berenstein"), s);
  ASSERT_TRUE(eng.reset(0.02, 0.0).ok);
  const int lsa = sc->tree.find("left_subclavian");
  ASSERT_GE(lsa, 0);
  double worst = -1.0;
  int first_in_lsa = -1, k = 0;
  while (eng.inserted_m() < 0.54 - 1e-9) {
    const StepReport& r = eng.step(eng.inserted_m() < 0.5 ? 5e-3 : 2e-3, 0.0);
    ASSERT_TRUE(r.ok) << "inserted " << r.inserted_m;
    worst = std::max(worst, r.max_penetration_m);
    if (r.tip_vessel == lsa && first_in_lsa < 0) first_in_lsa = k;
    ++k;
  }
  EXPECT_GE(first_in_lsa, 0);
  EXPECT_EQ(eng.tip_vessel(), lsa);
  // well inside the branch: the tip is past the parent's wall by more than its own radius
  const vessel::Vessel& v = sc->tree.vessel(lsa);
  const rod::Vec3 ostium = v.line.position(0.0);
  EXPECT_GT((eng.report().tip_W - ostium).norm(), 2.0 * v.r_max_m);
  EXPECT_LE(worst, s.max_penetration_m);
}

}  // namespace
}  // namespace cathlab::nav

namespace cathlab::nav {
namespace {

// Model no more than the scene needs: the default model (1.5 mm elements over the head + 10 mm,
// graded to 3 mm along the shaft) against the full model (1.5 mm everywhere) on the arch, wide
// Cobra (`cobra_c3`, measured when it was `cobra_c2`) pushed 400 mm from the femoral sheath
// (through the iliac bends into the descending aorta): tips within 0.1 mm with a third fewer active nodes and less work (active nodes x Newton iterations,
// summed over the steps: a deterministic cost; the wall time is printed, not asserted).
TEST(Arch, ReducedModelMatchesFullAtLowerCost) {
  auto sc = testing::scene(vessel::aortic_arch_scene(vessel::ArchType::I));
  const CatheterDef c = navio::load_catheter("cobra_c3");
  auto run = [&](const Settings& s, double& work, double& secs, int& nodes) {
    Engine eng(sc, c, s);
    eng.reset(0.02, 0.0);
    work = 0.0;
    secs = 0.0;
    while (eng.inserted_m() < 0.40 - 1e-9) {
      const StepReport& r = eng.step(5e-3, 0.0);
      EXPECT_TRUE(r.ok);
      work += static_cast<double>(eng.node_count() - 1 - eng.first_node()) * std::max(1, r.newton_iterations);
      secs += r.solve_time_s;
    }
    nodes = eng.node_count() - eng.first_node();
    return eng.report().tip_W;
  };
  Settings full;
  full.head_region_m = 1.0;
  full.shaft_element_m = full.head_element_m;
  Settings reduced;
  // equilibria in the compressed iliac span are flat: converge both tightly so that the
  // difference measured is the model's, not the stopping rule's
  full.force_tolerance_n = reduced.force_tolerance_n = 1e-7;
  double w_full, t_full, w_red, t_red;
  int n_full, n_red;
  const rod::Vec3 tip_full = run(full, w_full, t_full, n_full);
  const rod::Vec3 tip_red = run(reduced, w_red, t_red, n_red);
  std::printf("full: %d nodes, %.0f node-iterations, %.3f s; reduced: %d nodes, %.0f node-iterations, %.3f s; tip "
              "difference %.4f mm\n",
              n_full, w_full, t_full, n_red, w_red, t_red, (tip_full - tip_red).norm() * 1e3);
  EXPECT_LT((tip_full - tip_red).norm(), 0.1e-3);
  EXPECT_LT(3 * n_red, 2 * n_full);
  EXPECT_LT(w_red, w_full);
}

}  // namespace
}  // namespace cathlab::nav
