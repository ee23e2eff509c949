// problem_io: the documented examples load and solve; bad input names the field.
#include "cathlab/rod/problem_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace cathlab::rod {
namespace {

const std::string kExamples = std::string(CATHLAB_SOURCE_DIR) + "/docs/examples/rod/";

TEST(ProblemIo, ExamplesLoadAndSolve) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kExamples)) {
    if (entry.path().extension() != ".json") continue;
    ++count;
    Problem p;
    ASSERT_EQ(load_problem_file(entry.path().string(), p), "") << entry.path();
    RodModel m;
    RodData d;
    ASSERT_EQ(instantiate_problem(p, m, d), "") << entry.path();
    const Status st = solve(m, d, p.settings);
    EXPECT_TRUE(st.converged) << entry.path();
    EXPECT_TRUE(std::isfinite(st.energy));
  }
  EXPECT_GE(count, 3);
}

TEST(ProblemIo, CantileverExampleMatchesTable) {
  // k = 2: tip at x/L = 0.83935828, y/L = -0.49345748 (tests/data/accuracy), 32 elements
  Problem p;
  ASSERT_EQ(load_problem_file(kExamples + "cantilever_tip_force.json", p), "");
  RodModel m;
  RodData d;
  ASSERT_EQ(instantiate_problem(p, m, d), "");
  EXPECT_NEAR(m.elem[0].ei, 1.0, 1e-9);
  ASSERT_TRUE(solve(m, d, p.settings).converged);
  EXPECT_NEAR(d.pos.back().x(), 0.83935828, 1e-4);  // 32-element midpoint error is 3.4e-5 L
  EXPECT_NEAR(d.pos.back().y(), -0.49345748, 1e-4);
}

std::string error_of(const std::string& text) {
  Problem p;
  return parse_problem(text, p);
}

TEST(ProblemIo, BadInputNamesTheField) {
  const std::string sec = R"("section": {"outer_diameter_mm": 1, "youngs_modulus_mpa": 100})";
  EXPECT_EQ(error_of(R"({"reference": {"segments": [{"type": "straight", "length_mm": -1, )" + sec + "}]}}"),
            "reference.segments[0].length_mm: must be > 0");
  EXPECT_EQ(error_of(R"({"reference": {"segments": [{"type": "straight", )" + sec + "}]}}"),
            "reference.segments[0].length_mm: missing");
  EXPECT_EQ(error_of(R"({"reference": {"segments": [{"type": "arc", "radius_mm": 2, "angle_deg": 90, "color": 1, )" +
                     sec + "}]}}"),
            "reference.segments[0].color: unknown key");
  EXPECT_EQ(error_of(R"({"reference": {"segments": [{"type": "helix", )" + sec + "}]}}"),
            "reference.segments[0].type: must be \"straight\", \"arc\" or \"polyline\"");
  EXPECT_EQ(
      error_of(R"({"reference": {"segments": [{"type": "straight", "length_mm": 1, "section": {"outer_diameter_mm": 1, "inner_diameter_mm": 2, "youngs_modulus_mpa": 1}}]}})"),
      "reference.segments[0].section.inner_diameter_mm: must be < outer_diameter_mm");
  EXPECT_EQ(
      error_of(R"({"reference": {"segments": [{"type": "straight", "length_mm": 1, "section": {"outer_diameter_mm": 1, "youngs_modulus_mpa": 0}}]}})"),
      "reference.segments[0].section.youngs_modulus_mpa: must be > 0");
  EXPECT_EQ(error_of(R"({"variant": "best", "reference": {"segments": []}})"),
            "variant: must be \"paper\", \"leftlog\" or \"midpoint\"");
  EXPECT_EQ(error_of(R"({"loads": {}})"), "problem.reference: missing");
  EXPECT_EQ(error_of(R"({"reference": {"segments": [{"type": "straight", "length_mm": 1, )" + sec +
                     R"(}]}, "loads": {"point": [{"node": -1, "force_n": [1, 2]}]}})"),
            "loads.point[0].force_n: must be an array of 3 numbers");
  EXPECT_EQ(error_of(R"({"reference": {"segments": [{"type": "straight", "length_mm": 1, )" + sec +
                     R"(}]}, "solver": {"load_steps": 0}})"),
            "solver.load_steps: must be >= 1");
  EXPECT_NE(error_of("{").find("json:"), std::string::npos);
}

TEST(ProblemIo, NodeOutOfRangeAndMissingElementsAreReported) {
  Problem p;
  ASSERT_EQ(parse_problem(R"({"reference": {"segments": [{"type": "straight", "length_mm": 10, "elements": 4,
      "section": {"outer_diameter_mm": 1, "youngs_modulus_mpa": 100}}]},
      "loads": {"point": [{"node": 7, "force_n": [0, 1, 0]}]}})",
                          p),
            "");
  RodModel m;
  RodData d;
  EXPECT_EQ(instantiate_problem(p, m, d), "loads.point[0].node: 7 outside 0..4 (or -1..-5)");
  Problem q;
  ASSERT_EQ(parse_problem(R"({"reference": {"segments": [{"type": "straight", "length_mm": 10,
      "section": {"outer_diameter_mm": 1, "youngs_modulus_mpa": 100}}]}})",
                          q),
            "");
  EXPECT_EQ(instantiate_problem(q, m, d),
            "reference.segments[0].elements must be > 0 (or pass --elements)");
}

// a problem with one straight segment of the given section and element count, one load
std::string instantiate_error(const std::string& section, const std::string& elements, int load_node = -1) {
  Problem p;
  const std::string err = parse_problem(R"({"reference": {"segments": [{"type": "straight", "length_mm": 10, )" +
                                            elements + R"(, "section": )" + section + R"(}]},
      "loads": {"point": [{"node": )" + std::to_string(load_node) + R"(, "force_n": [0, 1, 0]}]}})",
                                        p);
  if (!err.empty()) return err;
  RodModel m;
  RodData d;
  return instantiate_problem(p, m, d);
}

TEST(ProblemIo, WhatCannotBeSolvedIsRefusedByName) {
  const std::string ok = R"({"outer_diameter_mm": 1, "youngs_modulus_mpa": 100})";
  EXPECT_EQ(instantiate_error(ok, R"("elements": 4)"), "");
  // too many elements: refused while parsing, before anything is allocated for them
  EXPECT_EQ(instantiate_error(ok, R"("elements": 1000000)"),
            "reference.segments[0].elements: must be in 1.." + std::to_string(kMaxElements));
  // a diameter whose stiffness underflows, a modulus that overflows in SI
  const std::string tiny = instantiate_error(R"({"outer_diameter_mm": 1e-300, "youngs_modulus_mpa": 100})", R"("elements": 4)");
  EXPECT_EQ(tiny.rfind("element 0: stiffness out of range", 0), 0u) << tiny;
  const std::string huge = instantiate_error(R"({"outer_diameter_mm": 1, "youngs_modulus_mpa": 1e308})", R"("elements": 4)");
  EXPECT_EQ(huge.rfind("reference.segments[0].section.youngs_modulus_mpa: too large", 0), 0u) << huge;
  // a load on the clamped node would do nothing
  EXPECT_EQ(instantiate_error(ok, R"("elements": 4)", 0),
            "loads.point[0].node: 0 is the clamped node (a load there goes into the clamp): use a free node 1..4");
  EXPECT_EQ(instantiate_error(ok, R"("elements": 4)", -5).rfind("loads.point[0].node: -5 is the clamped node", 0), 0u);
}

TEST(ProblemIo, AReferenceOfTooManyElementsIsRefusedBeforeItIsBuilt) {
  ReferenceSpec spec;
  Segment s;
  s.kind = Segment::Kind::straight;
  s.length = 1.0;
  spec.segments.push_back(s);
  std::vector<Vec3> nodes;
  std::vector<Section> secs;
  EXPECT_EQ(build_reference(spec, kMaxElements + 1, nodes, secs),
            "elements: " + std::to_string(kMaxElements + 1) + " in all is more than one rod may have (at most " +
                std::to_string(kMaxElements) + ")");
  EXPECT_TRUE(nodes.empty());
  EXPECT_EQ(build_reference(spec, 8, nodes, secs), "");
  EXPECT_EQ(nodes.size(), 9u);
}

TEST(ProblemIo, ArcReferenceIsACircle) {
  Problem p;
  ASSERT_EQ(parse_problem(R"({"elements": 36, "reference": {"segments": [{"type": "arc", "radius_mm": 10,
      "angle_deg": 360, "axis": [0, 0, 1], "section": {"outer_diameter_mm": 1, "youngs_modulus_mpa": 100}}]}})",
                          p),
            "");
  RodModel m;
  RodData d;
  ASSERT_EQ(instantiate_problem(p, m, d), "");
  ASSERT_EQ(m.nnode(), 37);
  for (const Vec3& q : m.ref_pos) EXPECT_NEAR((q - Vec3(0, 0.01, 0)).norm(), 0.01, 1e-15);
  EXPECT_LT((m.ref_pos.back() - m.ref_pos.front()).norm(), 1e-15);
}

}  // namespace
}  // namespace cathlab::rod
