// engine tests: insertion through the sheath, placement + relaxation invariants, bad input.
#include "cathlab/nav/engine.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "fixtures.hpp"

// counts heap allocations so a test can check that step() allocates nothing (malloc / free by
// design: tests/nav/CMakeLists.txt turns off GCC's mismatched-new-delete check for this file)
static std::atomic<long long> g_allocs{0};
void* operator new(std::size_t n) {
  ++g_allocs;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace cathlab::nav {
namespace {

using testing::scene;

Settings test_settings() {
  Settings s;
  s.wall_alpha = 1e8;
  return s;
}

bool all_finite(const Engine& e) {
  for (int i = e.first_node(); i < e.node_count(); ++i)
    if (!e.positions()[i].allFinite() || !e.rotations()[i].allFinite()) return false;
  return true;
}

// straight catheter, straight tube on the axis: the tip advances exactly with the insertion,
// nothing touches, and the placement alone is the equilibrium (no Newton iterations)
TEST(Engine, StraightTubeTipFollowsInsertion) {
  auto sc = scene(vessel::straight_tube_scene(0.2, 0.004));
  Engine eng(sc, testing::straight_catheter(0.3), test_settings());
  eng.reset(0.02, 0.0);
  for (int k = 0; k < 20; ++k) {
    const StepReport& r = eng.step(2.5e-3, 0.0);
    ASSERT_TRUE(r.ok);
    const double expect_z = sc->access.p_W.z() + r.inserted_m;
    EXPECT_NEAR(r.tip_W.z(), expect_z, 1e-9);
    EXPECT_NEAR(r.tip_W.head<2>().norm(), 0.0, 1e-9);
    EXPECT_EQ(r.contact_nodes, 0);
    EXPECT_EQ(r.tip_vessel, 0);
  }
  EXPECT_NEAR(eng.inserted_m(), 0.07, 1e-12);
  // pulling removes elements again at the insertion node
  const int first_in = eng.first_node();
  eng.step(-0.03, 0.0);
  EXPECT_GT(eng.first_node(), first_in);
  EXPECT_NEAR(eng.report().tip_W.z(), sc->access.p_W.z() + 0.04, 1e-9);
}

// the insertion node stands for the material point at the access point (paper Sec. 2): it sits
// on the access point, or (when the cut element would be shorter than the tip element) less
// than a tip element inside it standing for its own material point; the cut element is exactly
// the catheter between it and the next node, so in a straight tube the catheter stays
// unstrained after pushes and pulls of any size (a wrong cut length or pre-move position would
// strain it axially)
TEST(Engine, InsertionNodeOnTheAccessPointWithItsElementCutToTheBody) {
  auto sc = scene(vessel::straight_tube_scene(0.2, 0.004));
  const Settings s = test_settings();
  Engine eng(sc, testing::straight_catheter(0.3), s);
  eng.reset(0.02, 0.0);
  const Model& m = eng.model();
  int cut = 0, own = 0;
  auto check = [&](const char* what, int k) {
    const State& st = eng.state();
    const int f = eng.first_node();
    const double ustar = m.catheter.length_m - eng.inserted_m();
    const rod::Vec3 off = eng.positions()[f] - sc->access.p_W;
    if (st.first_u_m == ustar) {
      ++cut;
      EXPECT_LT(off.norm(), 1e-12) << what << k;
      EXPECT_NEAR(st.rodm.elem[f].length, m.u_node[f + 1] - ustar, 1e-15) << what << k;
      EXPECT_LE(m.u_node[f], ustar + 1e-12) << what << k;  // the node's own point is not in the body
      EXPECT_GE(m.u_node[f + 1] - ustar, s.tip_element_m) << what << k;
    } else {
      ++own;
      EXPECT_EQ(st.first_u_m, m.u_node[f]) << what << k;
      EXPECT_GE(m.u_node[f], ustar) << what << k;
      EXPECT_LT(m.u_node[f] - ustar, s.tip_element_m) << what << k;
      EXPECT_NEAR(off.dot(sc->access.dir_W.normalized()), m.u_node[f] - ustar, 1e-12) << what << k;
      EXPECT_EQ(st.rodm.elem[f].length, m.rod.elem[f].length) << what << k;
    }
    for (int e = 0; e < m.rod.nelem(); ++e)
      if (e != st.cut_elem) {
        ASSERT_EQ(st.rodm.elem[e].length, m.rod.elem[e].length) << what << k << " element " << e;
      }
    EXPECT_TRUE(rod::element_constants_match(st.rodm, 0, st.rodm.nelem())) << what << k;  // the kernels' copy
    EXPECT_LT(st.rod.elastic_energy, 1e-18) << what << k;  // [J]
    EXPECT_NEAR(eng.report().tip_W.z(), sc->access.p_W.z() + eng.inserted_m(), 1e-9) << what << k;
  };
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(eng.step(0.37e-3 + 0.011e-3 * k, 0.0).ok);
    check("push ", k);
  }
  for (int k = 0; k < 40; ++k) {
    ASSERT_TRUE(eng.step(-(0.53e-3 + 0.007e-3 * k), 0.0).ok);
    check("pull ", k);
  }
  EXPECT_GT(cut, 50);
  EXPECT_GT(own, 0);  // the short-cut rule was exercised
}

// the torus: a straight catheter pushed round a constant-curvature tube rides on the outer
// wall, stays within the penetration limit, pushes on the wall, and never makes a NaN
TEST(Engine, TorusStaysInsideWithContactForces) {
  auto sc = scene(vessel::torus_tube_scene(0.05, 0.005, 270.0));
  const Settings s = test_settings();
  Engine eng(sc, testing::straight_catheter(0.5), s);
  eng.reset(0.01, 0.0);
  double last_angle = -1.0;
  for (int k = 0; k < 15; ++k) {
    const StepReport& r = eng.step(10e-3, 0.0);
    ASSERT_TRUE(r.ok) << "step " << k;
    ASSERT_TRUE(all_finite(eng));
    EXPECT_LE(r.max_penetration_m, s.max_penetration_m);
    EXPECT_EQ(r.tip_vessel, 0);
    // the tip travels round the arc (angle about the torus centre grows)
    const double ang = std::atan2(r.tip_W.y(), r.tip_W.x());
    const double unwrapped = ang < 0 ? ang + 2 * std::numbers::pi : ang;
    EXPECT_GT(unwrapped, last_angle);
    last_angle = unwrapped;
    if (k > 2) {
      EXPECT_GT(r.contact_nodes, 0);
      EXPECT_GT(r.max_wall_force_n, 0.0);
    }
  }
  // the wall forces point inwards (towards the torus centre line) where they act
  int inward = 0, acting = 0;
  for (int i = eng.first_node() + 1; i < eng.node_count(); ++i) {
    const rod::Vec3 f = eng.wall_force()[i];
    if (f.norm() < 1e-6) continue;
    ++acting;
    const rod::Vec3 p = eng.positions()[i];
    const rod::Vec3 radial(p.x(), p.y(), 0.0);
    if (f.dot(radial) < 0.0) ++inward;
  }
  EXPECT_GT(acting, 0);
  EXPECT_EQ(inward, acting);
}

// a step after the first few allocates nothing (the state is sized once)
TEST(Engine, StepDoesNotAllocate) {
  auto sc = scene(vessel::torus_tube_scene(0.05, 0.005, 270.0));
  Engine eng(sc, testing::straight_catheter(0.5), test_settings());
  eng.reset(0.03, 0.0);
  eng.step(1e-3, 0.1);
  const long long before = g_allocs.load();
  for (int k = 0; k < 5; ++k) eng.step(2e-3, 0.05);
  EXPECT_EQ(g_allocs.load() - before, 0);
  // and the rigid move of a free catheter (straight tube, nothing touches), budget included
  Settings s = test_settings();
  s.step_iteration_budget = 3;
  Engine free_eng(scene(vessel::straight_tube_scene(0.2, 0.004)), testing::straight_catheter(0.3), s);
  free_eng.reset(0.03, 0.0);
  free_eng.step(1e-3, 0.1);
  const long long before_free = g_allocs.load();
  for (int k = 0; k < 5; ++k) free_eng.step(2e-3, 0.05);
  EXPECT_GT(free_eng.state().rigid_substeps, 0);
  EXPECT_EQ(g_allocs.load() - before_free, 0);
}

// a large command is cut into substeps and still lands on the target
TEST(Engine, LargeCommandIsSubdivided) {
  auto sc = scene(vessel::torus_tube_scene(0.05, 0.005, 270.0));
  Settings s = test_settings();
  Engine eng(sc, testing::straight_catheter(0.5), s);
  eng.reset(0.01, 0.0);
  const StepReport& r = eng.set_target(0.06, 0.5);
  EXPECT_TRUE(r.reached);
  EXPECT_GE(r.substeps, static_cast<int>(std::ceil(0.05 / s.max_push_substep_m)));
  EXPECT_NEAR(r.inserted_m, 0.06, 1e-12);
  EXPECT_NEAR(r.twist_rad, 0.5, 1e-12);
  EXPECT_LE(r.max_penetration_m, s.max_penetration_m);
}

// targets beyond the catheter are clamped, non-finite commands ignored
TEST(Engine, CommandsAreClamped) {
  auto sc = scene(vessel::straight_tube_scene(0.2, 0.004));
  Engine eng(sc, testing::straight_catheter(0.1), test_settings());
  eng.reset(0.01, 0.0);
  eng.set_target(-1.0, 0.0);
  EXPECT_NEAR(eng.inserted_m(), eng.model().min_inserted_m, 1e-12);
  eng.set_target(0.03, std::nan(""));
  EXPECT_NEAR(eng.inserted_m(), 0.03, 1e-12);
  EXPECT_TRUE(std::isfinite(eng.twist_rad()));
  EXPECT_TRUE(all_finite(eng));
}

TEST(Engine, BadInputNamesTheField) {
  auto sc = scene(vessel::straight_tube_scene());
  Settings s = test_settings();
  s.wall_alpha = -1.0;
  try {
    Engine eng(sc, testing::straight_catheter(0.1), s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("wall_alpha"), std::string::npos) << e.what();
  }
  CatheterDef c = testing::straight_catheter(0.1);
  c.zones[0].section.youngs_modulus = 0.0;
  try {
    Engine eng(sc, c, test_settings());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("zones[0].youngs_modulus"), std::string::npos) << e.what();
  }
  // the budget and Newton switches
  Settings b1 = test_settings(), b2 = test_settings(), b3 = test_settings();
  b1.step_iteration_budget = -1;
  b2.step_time_budget_s = std::nan("");
  b3.plain_newton_iterations = -2;
  EXPECT_NE(validate_settings(b1).find("step_iteration_budget"), std::string::npos);
  EXPECT_NE(validate_settings(b2).find("step_time_budget_s"), std::string::npos);
  EXPECT_NE(validate_settings(b3).find("plain_newton_iterations"), std::string::npos);
  EXPECT_EQ(validate_settings(test_settings()), "");
}

// material coordinates are fixed: the head keeps its fine elements wherever it is
TEST(Model, HeadStaysFine) {
  auto sc = scene(vessel::straight_tube_scene());
  Settings s = test_settings();
  s.head_element_m = 1e-3;
  s.head_region_m = 0.05;
  s.shaft_element_m = 10e-3;
  auto m = make_model(sc, testing::straight_catheter(1.0), s);
  const int nn = m->nnode();
  for (int e = 0; e < nn - 1; ++e) {
    const double from_tip = 1.0 - m->u_node[e + 1];
    const double l = m->u_node[e + 1] - m->u_node[e];
    if (from_tip < 0.05 - 1e-9) {
      EXPECT_LE(l, 1e-3 + 1e-12);
    }
    EXPECT_LE(l, 1.5 * 10e-3);
  }
  EXPECT_LT(nn, 200);
  EXPECT_NEAR(m->u_node.back(), 1.0, 1e-15);
}

// a preformed head longer than the head region is fine all along (plus the margin behind it):
// a 3 mm element on a 10 mm-radius curve would cut it by 0.1 mm
TEST(Model, FineRegionCoversAPreformedHeadLongerThanIt) {
  auto sc = scene(vessel::straight_tube_scene());
  Settings s = test_settings();
  s.head_element_m = 1e-3;
  s.head_region_m = 0.02;
  s.head_margin_m = 0.005;
  s.shaft_element_m = 10e-3;
  CatheterDef c = testing::straight_catheter(1.0);
  ShapePiece arc;
  arc.kind = ShapePiece::Kind::arc;
  arc.radius_m = 0.01;
  arc.angle_rad = 3.0;  // 30 mm of curve
  ShapePiece tip;
  tip.length_m = 0.01;
  c.head = {arc, tip};
  ASSERT_NEAR(c.head_length(), 0.04, 1e-12);
  EXPECT_NEAR(fine_region_m(c, s), 0.045, 1e-12);
  auto m = make_model(sc, c, s);
  int fine = 0;
  for (int e = 0; e + 1 < m->nnode(); ++e) {
    const double from_tip = 1.0 - m->u_node[e + 1];
    const double l = m->u_node[e + 1] - m->u_node[e];
    if (from_tip < 0.045 - 1e-9) {
      EXPECT_LE(l, 1e-3 + 1e-12) << "element " << e << " at " << from_tip << " m from the tip";
      ++fine;
    }
  }
  EXPECT_GE(fine, 45);
  // a short head leaves the region as set
  c.head = {tip};
  EXPECT_NEAR(fine_region_m(c, s), 0.02, 1e-12);
}

}  // namespace
}  // namespace cathlab::nav
