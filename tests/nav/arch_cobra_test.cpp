// arch: the Cobra C2 selects the left subclavian from the femoral access by the usual
// "overshoot, turn the tip up, pull back" manoeuvre (docs/examples/moves/arch_cobra_lsa.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "cathlab/nav/engine.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "fixtures.hpp"

namespace cathlab::nav {
namespace {

// builtin aortic_arch_I, default settings, the library's 5 F Cobra C2 from the right femoral
// sheath: push in 5 mm steps to 460 mm and 2 mm steps to 520 mm (the tip is then past the left
// subclavian, on the arch roof towards the left carotid), turn the hub 2 rad in 0.5 rad steps
// (the tip swings to the great-vessel side), then pull back 1 mm at a time: the hooked tip drops
// into the left subclavian ostium on the way back. Every step must converge with the catheter
// never more than 0.1 mm outside the wall.
// Measured: enters the LSA at 518 mm inserted (tip 12.6 mm from the branch's first centreline
// point, at the ostium; 0.015 mm penetration in that step). The window is narrow (docs/nav.md):
// overshooting to 518 or 522 mm, or turning 1.5-1.75 rad, misses or does not converge, and from
// the engaged state a further push or pull does not converge (the hook snaps out).
TEST(Arch, CobraPullBackEngagesTheLeftSubclavian) {
  auto sc = testing::scene(vessel::aortic_arch_scene(vessel::ArchType::I));
  const Settings s;
  Engine eng(sc, navio::load_catheter("cobra_c2"), s);
  ASSERT_TRUE(eng.reset(0.02, 0.0).ok);
  const int lsa = sc->tree.find("left_subclavian"), arch = sc->tree.find("aortic_arch");
  ASSERT_GE(lsa, 0);
  ASSERT_GE(arch, 0);
  double worst = -1.0;
  auto step = [&](double push_m, double twist_rad) -> const StepReport& {
    const StepReport& r = eng.step(push_m, twist_rad);
    EXPECT_TRUE(r.ok) << "inserted " << r.inserted_m << " twist " << twist_rad;
    worst = std::max(worst, r.max_penetration_m);
    return r;
  };
  while (eng.inserted_m() < 0.46 - 1e-9) step(5e-3, 0.0);
  while (eng.inserted_m() < 0.52 - 1e-9) step(2e-3, 0.0);
  // pushing alone has not found it: the tip is on the arch roof beyond the ostium
  ASSERT_EQ(eng.tip_vessel(), arch);
  for (int k = 0; k < 4; ++k) step(0.0, 0.5);
  ASSERT_EQ(eng.tip_vessel(), arch);  // turning alone does not engage either
  int pulled_mm = 0;
  while (pulled_mm < 6 && eng.tip_vessel() != lsa) {
    if (!step(-1e-3, 0.0).ok) break;
    ++pulled_mm;
  }
  EXPECT_EQ(eng.tip_vessel(), lsa) << "pulled " << pulled_mm << " mm";
  EXPECT_GE(pulled_mm, 1);
  // the tip is at the branch, past the arch's centre-to-wall distance: more than two branch
  // radii from its first centreline point (which lies on the arch centreline)
  const vessel::Vessel& v = sc->tree.vessel(lsa);
  EXPECT_GT((eng.report().tip_W - v.line.position(0.0)).norm(), 2.0 * v.r_max_m);
  EXPECT_LE(worst, s.max_penetration_m);
}

}  // namespace
}  // namespace cathlab::nav
