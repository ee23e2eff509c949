// scene tests: the built-in scenes build cleanly with the stated dimensions; scene validation.
#include "cathlab/vessel/scene.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cathlab/vessel/builtin.hpp"
#include "cathlab/vessel/error.hpp"

namespace cathlab::vessel {
namespace {

TEST(Scene, EveryBuiltinBuildsWithoutWarnings) {
  for (const std::string& name : builtin_scene_names()) {
    const Scene sc = build_scene(builtin_scene_def(name));
    EXPECT_EQ(sc.name, name);
    EXPECT_TRUE(sc.warnings.empty()) << name << ": " << (sc.warnings.empty() ? "" : sc.warnings[0]);
    EXPECT_GE(sc.access.vessel, 0);
    EXPECT_TRUE(sc.c_arm.isocentre_W.has_value());
  }
}

TEST(Scene, YTubeHasThePapersDimensions) {
  const Scene sc = build_scene(y_tube_scene());
  ASSERT_EQ(sc.tree.size(), 3);
  for (const Vessel& v : sc.tree.vessels()) {
    EXPECT_DOUBLE_EQ(v.r_min_m, 0.01);
    EXPECT_DOUBLE_EQ(v.r_max_m, 0.01);
    EXPECT_NEAR(v.length_m, 0.06, 1e-12);
  }
  ASSERT_TRUE(sc.catheter_length_m);
  EXPECT_DOUBLE_EQ(*sc.catheter_length_m, 0.1);
  // 60 degrees between the branches
  const Eigen::Vector3d a = sc.tree.vessel(1).line.eval(0).dc, b = sc.tree.vessel(2).line.eval(0).dc;
  EXPECT_NEAR(std::acos(a.normalized().dot(b.normalized())), std::numbers::pi / 3, 1e-12);
  EXPECT_EQ(sc.tree.vessel(1).parent, 0);
  EXPECT_NEAR(sc.tree.vessel(1).parent_s_m, 0.06, 1e-12);
}

TEST(Scene, TorusTubeHasConstantCurvature) {
  const Scene sc = build_scene(torus_tube_scene(0.05, 0.005, 270));
  const Centreline& line = sc.tree.vessel(0).line;
  for (int i = 0; i <= 200; ++i) {
    const CurvePoint cp = line.eval(line.s_end() * i / 200);
    const double sp = cp.dc.norm();
    const double kappa = cp.dc.cross(cp.ddc).norm() / (sp * sp * sp);
    // C1 cubics carry curvature only approximately: within 2% of 1/50 mm
    EXPECT_NEAR(kappa, 20.0, 0.4) << i;
  }
  EXPECT_NEAR(sc.tree.vessel(0).length_m, 0.05 * 1.5 * std::numbers::pi, 1e-5);
}

// vertical drop from the top of the arch centreline to the BCT origin, in LCCA origin diameters
double bct_drop_in_lcca_diameters(const Scene& sc) {
  const Vessel& arch = sc.tree.vessel(sc.tree.find("aortic_arch"));
  double top = -1e9;
  for (const auto& s : sc.tree.sample(sc.tree.find("aortic_arch"), 0.0005)) top = std::max(top, s.p_W.z());
  const Vessel& bct = sc.tree.vessel(sc.tree.find("brachiocephalic_trunk"));
  (void)arch;
  return (top - bct.line.position(0).z()) / 8.28e-3;
}

TEST(Scene, ArchTypesFollowTheBrachiocephalicDropDefinition) {
  const double d1 = bct_drop_in_lcca_diameters(build_scene(aortic_arch_scene(ArchType::I)));
  const double d2 = bct_drop_in_lcca_diameters(build_scene(aortic_arch_scene(ArchType::II)));
  const double d3 = bct_drop_in_lcca_diameters(build_scene(aortic_arch_scene(ArchType::III)));
  EXPECT_LT(d1, 1.0);
  EXPECT_GT(d2, 1.0);
  EXPECT_LT(d2, 2.0);
  EXPECT_GT(d3, 2.0);
}

TEST(Scene, ArchHasTheNamedVesselsAndFemoralAccess) {
  const Scene sc = build_scene(aortic_arch_scene(ArchType::II));
  for (const char* n : {"ascending_aorta", "aortic_arch", "descending_aorta", "abdominal_aorta", "brachiocephalic_trunk",
                        "right_subclavian", "right_common_carotid", "left_common_carotid", "left_subclavian",
                        "right_common_iliac", "right_external_iliac", "right_common_femoral", "left_common_femoral"})
    EXPECT_GE(sc.tree.find(n), 0) << n;
  EXPECT_EQ(sc.tree.vessel(sc.access.vessel).name, "right_common_femoral");
  // the sheath points retrograde, against the femoral flow direction (flow runs along s)
  const Vessel& cfa = sc.tree.vessel(sc.access.vessel);
  EXPECT_EQ(cfa.flow, Flow::along_s);
  EXPECT_LT(sc.access.dir_W.dot(cfa.line.eval(sc.access.s_m).dc), -0.9);
  // right is -x in LPS
  EXPECT_LT(sc.access.p_W.x(), sc.tree.vessel(sc.tree.find("abdominal_aorta")).line.position(1.0).x());
  // topology: the femoral path leads up to the ascending aorta
  int v = sc.access.vessel, hops = 0;
  while (sc.tree.vessel(v).parent >= 0) v = sc.tree.vessel(v).parent, ++hops;
  EXPECT_EQ(sc.tree.vessel(v).name, "ascending_aorta");
  EXPECT_EQ(hops, 6);
  // Hager 2002 ascending diameter 30.9 mm at mid ascending aorta
  const Vessel& asc = sc.tree.vessel(sc.tree.find("ascending_aorta"));
  EXPECT_NEAR(2 * asc.line.radius(0.5 * asc.line.s_end()), 30.9e-3, 1e-9);
}

TEST(Scene, SyntheticTreesBuild) {
  for (int n : {1, 10, 100}) {
    std::vector<std::string> w;
    const Tree t = Tree::build(synthetic_tree(n), &w);
    EXPECT_EQ(t.size(), n);
    EXPECT_TRUE(w.empty());
  }
}

TEST(Scene, BadScenesNameTheField) {
  auto err = [](const SceneDef& d) {
    try {
      (void)build_scene(d);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SceneDef d = straight_tube_scene();
  d.access_p_W = Eigen::Vector3d(0.02, 0, 0.05);
  EXPECT_NE(err(d).find("access.position: lies 16.00 mm outside every vessel (nearest 'tube')"), std::string::npos)
      << err(d);
  d = straight_tube_scene();
  d.access_dir_W = Eigen::Vector3d::Zero();
  EXPECT_NE(err(d).find("access.direction"), std::string::npos);
  d = straight_tube_scene();
  d.c_arm.sod_m = 2.0;
  EXPECT_NE(err(d).find("c_arm.sod"), std::string::npos);
  d = straight_tube_scene();
  d.display.width_px = 0;
  EXPECT_NE(err(d).find("display.width_px"), std::string::npos);
  EXPECT_THROW((void)builtin_scene_def("nope"), Error);
}

}  // namespace
}  // namespace cathlab::vessel
