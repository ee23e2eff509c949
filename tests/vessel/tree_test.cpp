// tree tests: validation at build (field names in errors), topology, sampling.
#include "cathlab/vessel/tree.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "cathlab/vessel/error.hpp"

namespace cathlab::vessel {
namespace {

VesselDef straight(const std::string& name, Eigen::Vector3d a, Eigen::Vector3d b, double r) {
  VesselDef v;
  v.name = name;
  v.points_m = {a, b};
  v.radii_m = {r, r};
  return v;
}

VesselDef arc(const std::string& name, double rc, double r, int n = 13) {
  VesselDef v;
  v.name = name;
  for (int i = 0; i < n; ++i) {
    const double t = std::numbers::pi * i / (n - 1);
    v.points_m.emplace_back(rc * std::cos(t), rc * std::sin(t), 0);
    v.radii_m.push_back(r);
  }
  return v;
}

std::string build_error(const TreeDef& def) {
  try {
    (void)Tree::build(def);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Tree, RadiusAboveRadiusOfCurvatureIsRejectedWithItsPlace) {
  TreeDef def;
  def.vessels.push_back(arc("bend", 0.01, 0.012));
  const std::string e = build_error(def);
  EXPECT_NE(e.find("vessels[0] 'bend'.radii["), std::string::npos) << e;
  EXPECT_NE(e.find("radius of curvature"), std::string::npos) << e;
}

TEST(Tree, ClampPolicyShrinksRadiiAndWarns) {
  TreeDef def;
  def.vessels.push_back(arc("bend", 0.01, 0.012));
  def.radius_policy = RadiusPolicy::clamp;
  std::vector<std::string> warnings;
  const Tree t = Tree::build(def, &warnings);
  EXPECT_FALSE(warnings.empty());
  EXPECT_LE(t.vessel(0).max_r_kappa, def.clamp_ratio + 1e-6);
  EXPECT_NE(warnings.front().find("clamped"), std::string::npos);
}

TEST(Tree, NearLimitRadiusIsAWarning) {
  TreeDef def;
  def.vessels.push_back(arc("bend", 0.01, 0.0095));
  std::vector<std::string> warnings;
  (void)Tree::build(def, &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("'bend'"), std::string::npos);
}

TEST(Tree, BadDefinitionsNameTheField) {
  {
    TreeDef def;
    EXPECT_NE(build_error(def).find("vessels"), std::string::npos);
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("a", {0, 0, 0}, {0.1, 0, 0}, 0.01));
    def.vessels[0].radii_m[1] = -1;
    EXPECT_NE(build_error(def).find("vessels[0] 'a'.radii[1]"), std::string::npos);
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("a", {0, 0, 0}, {0.1, 0, 0}, 0.01));
    def.vessels[0].points_m[1].x() = NAN;
    EXPECT_NE(build_error(def).find("'a'.points[1]"), std::string::npos);
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("a", {0, 0, 0}, {0, 0, 0}, 0.01));
    EXPECT_NE(build_error(def).find("coincides"), std::string::npos);
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("a", {0, 0, 0}, {0.1, 0, 0}, 0.01));
    def.vessels.push_back(straight("a", {0, 0, 0}, {0, 0.1, 0}, 0.01));
    EXPECT_NE(build_error(def).find("vessels[1] 'a'.name: duplicate"), std::string::npos);
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("a", {0, 0, 0}, {0.1, 0, 0}, 0.01));
    def.vessels[0].parent = "nope";
    EXPECT_NE(build_error(def).find("'a'.parent: no vessel named 'nope'"), std::string::npos);
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("a", {0, 0, 0}, {0.1, 0, 0}, 0.01));
    def.vessels.push_back(straight("b", {0, 0, 0}, {0.0, 0.1, 0}, 0.01));
    def.vessels[0].parent = def.vessels[1].name;
    def.vessels[1].parent = def.vessels[0].name;
    EXPECT_NE(build_error(def).find("cycle"), std::string::npos);
  }
  {
    // radius growing faster than the centreline: the wall folds
    TreeDef def;
    def.vessels.push_back(straight("cone", {0, 0, 0}, {0.01, 0, 0}, 0.001));
    def.vessels[0].radii_m[1] = 0.02;
    EXPECT_NE(build_error(def).find("'cone'.radii[0..1]: radius changes faster"), std::string::npos);
  }
}

TEST(Tree, ChildMustStartInsideItsParent) {
  TreeDef def;
  def.vessels.push_back(straight("trunk", {0, 0, 0}, {0.1, 0, 0}, 0.01));
  def.vessels.push_back(straight("branch", {0.05, 0.02, 0}, {0.05, 0.1, 0}, 0.005));
  def.vessels[1].parent = "trunk";
  const std::string e = build_error(def);
  EXPECT_NE(e.find("vessels[1] 'branch'.points[0]: lies 10.00 mm outside its parent 'trunk'"), std::string::npos)
      << e;
  def.vessels[1].points_m[0].y() = 0.005;
  const Tree t = Tree::build(def);
  EXPECT_EQ(t.vessel(1).parent, 0);
  EXPECT_EQ(t.vessel(0).children, std::vector<int>{1});
  EXPECT_NEAR(t.vessel(1).parent_s_m, 0.05, 1e-12);
}

TEST(Tree, SamplingFollowsArcLength) {
  TreeDef def;
  def.vessels.push_back(arc("bend", 0.05, 0.005));
  const Tree t = Tree::build(def);
  const auto samples = t.sample(0, 0.002);
  const double len = t.vessel(0).length_m;
  EXPECT_NEAR(len, 0.05 * std::numbers::pi, 1e-5);
  ASSERT_EQ(samples.size(), static_cast<size_t>(std::ceil(len / 0.002)) + 1);
  for (size_t i = 1; i < samples.size(); ++i) {
    // chord between equal arc steps on a circle of radius 50 mm
    const double step = len / static_cast<double>(samples.size() - 1);
    EXPECT_NEAR((samples[i].p_W - samples[i - 1].p_W).norm(), 2 * 0.05 * std::sin(step / 0.1), 2e-6);
    EXPECT_NEAR(samples[i].r_m, 0.005, 1e-12);
  }
}

}  // namespace
}  // namespace cathlab::vessel

namespace cathlab::vessel {
namespace {

// found by the scene fuzzer: one control point 32 km away made the index build take ~20 s;
// a vessel beyond anatomical length or below a capillary-free radius is refused by name instead
TEST(Tree, ImplausibleLengthAndRadiusAreRejectedByName) {
  {
    TreeDef def;
    def.vessels.push_back(straight("far", {0, 0, 0}, {32369.659, 0, 0}, 0.00375));
    const std::string e = build_error(def);
    EXPECT_NE(e.find("'far'.points"), std::string::npos) << e;
    EXPECT_NE(e.find("not anatomy"), std::string::npos) << e;
  }
  {
    TreeDef def;
    def.vessels.push_back(straight("thin", {0, 0, 0}, {0.1, 0, 0}, 1e-6));
    EXPECT_NE(build_error(def).find("'thin'.radii[0]"), std::string::npos);
  }
  {
    TreeDef def;  // the bounds themselves are accepted
    def.vessels.push_back(straight("ok", {0, 0, 0}, {kMaxVesselLength_m * 0.999, 0, 0}, 0.004));
    EXPECT_EQ(build_error(def), "");
  }
}

}  // namespace
}  // namespace cathlab::vessel
