// nav/vessel -> render: the same physical points, render's y = -LPS y, samples on the tree
#include "cathlab/session/adapt.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cathlab/render/contrast.hpp"

#include "cathlab/nav/engine.hpp"
#include "cathlab/session/session.hpp"
#include "cathlab/vessel/builtin.hpp"

namespace cathlab::session {
namespace {

TEST(Adapt, AnatomyFollowsTheTreeInRenderFrame) {
  const auto scene = load_scene("builtin:aortic_arch_I");
  const render::Anatomy a = to_anatomy(*scene, 2e-3);
  ASSERT_EQ(static_cast<int>(a.vessels.size()), scene->tree.size());
  for (int i = 0; i < scene->tree.size(); ++i) {
    const auto& v = scene->tree.vessel(i);
    const auto& rv = a.vessels[i];
    EXPECT_EQ(rv.name, v.name);
    EXPECT_EQ(rv.parent, v.parent);
    const auto s = scene->tree.sample(i, 2e-3);
    ASSERT_EQ(rv.centreline_m.size(), s.size());
    // every sample is the tree's point with y negated, and lies on the lumen axis (d = -r)
    for (std::size_t k = 0; k < s.size(); k += 7) {
      EXPECT_EQ(rv.centreline_m[k].x(), s[k].p_W.x());
      EXPECT_EQ(rv.centreline_m[k].y(), -s[k].p_W.y());
      EXPECT_EQ(rv.radius_m[k], s[k].r_m);
      EXPECT_LE(scene->tree.distance(s[k].p_W, 0.0), -0.9 * s[k].r_m);
    }
  }
  // the descending aorta lies posterior to the ascending one: LPS y > 0 there, render y < 0
  const int desc = scene->tree.find("descending_aorta"), asc = scene->tree.find("ascending_aorta");
  ASSERT_GE(desc, 0);
  EXPECT_LT(a.vessels[desc].centreline_m.front().y(), a.vessels[asc].centreline_m.back().y());
}

TEST(Adapt, AortaCarriesTheCardiacOutputAndAnAortogramIsNotOverDiluted) {
  const auto scene = load_scene("builtin:aortic_arch_I");
  const render::Anatomy a = to_anatomy(*scene, 2e-3);
  const int arch = scene->tree.find("aortic_arch"), desc = scene->tree.find("descending_aorta");
  ASSERT_GE(arch, 0);
  ASSERT_GE(desc, 0);
  EXPECT_NEAR(a.vessels[arch].mean_flow_m3_s * 6e4, 5.0, 1e-12);  // L/min
  // conservation: the descending aorta carries less than the arch, the difference is what
  // the supra-aortic branches take (two carotids + two subclavians: 1.33 L/min)
  EXPECT_NEAR((a.vessels[arch].mean_flow_m3_s - a.vessels[desc].mean_flow_m3_s) * 6e4, 1.33, 1e-9);
  // the demo's 15 mL/s aortogram at the arch top mixes into 83 mL/s, not the velocity rule's
  // ~190 mL/s: at least 1.8x denser than that rule at the arch's own radius
  render::ContrastParams p;
  p.injection_rate_m3_s = 15e-6;
  p.bolus_volume_m3 = 20e-6;
  const auto& v = a.vessels[arch];
  const std::size_t mid = v.centreline_m.size() / 2;
  const double r = v.radius_m[mid];
  const double q_rule = p.mean_to_peak_flow * v.blood_velocity_m_s * M_PI * r * r;
  render::ContrastTransport ct(a, p);
  ASSERT_TRUE(ct.start_injection(0.0, v.centreline_m[mid]));
  const double dur = p.bolus_volume_m3 / p.injection_rate_m3_s;
  ct.update(dur + 0.05);
  const double lag = 1.0 - std::exp(-dur / p.washout_time_constant_s);
  const int downstream = static_cast<int>(mid) + (v.flow_toward_end ? 2 : -2);
  const double c = ct.concentration(arch, downstream);
  const double c_rule = p.injection_rate_m3_s / (p.injection_rate_m3_s + q_rule) * lag;
  EXPECT_GT(c, 1.8 * c_rule) << "c " << c << " rule " << c_rule << " (r " << r * 1e3 << " mm)";
  EXPECT_LT(c, p.max_mix_fraction);
  // vessels without a known figure keep the rule (0)
  const int lsa = scene->tree.find("left_subclavian");
  ASSERT_GE(lsa, 0);
  EXPECT_EQ(a.vessels[lsa].mean_flow_m3_s, 0.0);
}

TEST(Adapt, PoseIsTheActiveNodesWithTheTipLast) {
  const auto scene = load_scene("builtin:straight_tube");
  nav::Engine e(scene, load_catheter("straight", 0.3), nav::Settings{});
  e.reset(0.05, 0.0);
  render::CatheterPose pose;
  to_pose(e, pose);
  ASSERT_EQ(static_cast<int>(pose.nodes_m.size()), e.node_count() - e.first_node());
  EXPECT_EQ(pose.nodes_m.back(), lps_to_render(e.report().tip_W));
  EXPECT_EQ(pose.outer_radius_m, e.model().max_radius_m);
  render::validate(pose);
}

TEST(Adapt, CArmFromScene) {
  const auto scene = load_scene("builtin:aortic_arch_I");
  const render::CArmPose c = carm_from_scene(*scene);
  EXPECT_NEAR(c.lao_rad, scene->c_arm.lao_deg * M_PI / 180.0, 1e-15);
  EXPECT_EQ(c.isocentre_m, lps_to_render(*scene->c_arm.isocentre_W));
  render::validate(c);
}

TEST(Catheters, LibraryNamesLoadAndUnknownNamesListTheLibrary) {
  EXPECT_EQ(load_catheter("vertebral").name, "vertebral");
  EXPECT_DOUBLE_EQ(load_catheter("straight", 0.4).length_m, 0.4);
  try {
    load_catheter("no_such_catheter");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_catheter"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cobra_c2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cathlab::session
