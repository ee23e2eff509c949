// scene file tests: builtins round trip through JSON, example files load, .vtp references
// resolve, and errors name the field (or line:column for syntax).
#include "cathlab/vesselio/scene_json.hpp"

#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "cathlab/vessel/builtin.hpp"
#include "cathlab/vessel/error.hpp"
#include "vtp_writer.hpp"

namespace cathlab::vesselio {
namespace {

std::string error_of(const std::string& text) {
  try {
    (void)vessel::build_scene(parse_scene_json(text, ".", "s.json"));
  } catch (const vessel::Error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneJson, BuiltinsRoundTripThroughJson) {
  for (const std::string& name : vessel::builtin_scene_names()) {
    SCOPED_TRACE(name);
    const vessel::SceneDef def = vessel::builtin_scene_def(name);
    const vessel::Scene a = vessel::build_scene(def);
    const vessel::Scene b = vessel::build_scene(parse_scene_json(scene_to_json(def), ".", name));
    ASSERT_EQ(a.tree.size(), b.tree.size());
    EXPECT_EQ(a.access.vessel, b.access.vessel);
    EXPECT_EQ(a.catheter_length_m.has_value(), b.catheter_length_m.has_value());
    EXPECT_DOUBLE_EQ(a.c_arm.lao_deg, b.c_arm.lao_deg);
    // points are written to 1e-6 mm: distances agree to a few 1e-9 m
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0, 1);
    const Eigen::Vector3d lo = a.tree.bounds_min(), hi = a.tree.bounds_max();
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d p = lo + (hi - lo).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      EXPECT_NEAR(a.tree.distance(p, 0), b.tree.distance(p, 0), 1e-8);
    }
  }
}

TEST(SceneJson, ExampleScenesLoadAndBuild) {
  const std::filesystem::path dir = std::filesystem::path(CATHLAB_SOURCE_DIR) / "docs/examples/scenes";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    const vessel::Scene sc = vessel::build_scene(load_scene_file(e.path()));
    EXPECT_GT(sc.tree.size(), 0);
    EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();
    ++n;
  }
  EXPECT_GE(n, 2);
}

TEST(SceneJson, ImportsVtpCentrelinesRelativeToTheSceneFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "cathlab_vesselio_test";
  std::filesystem::create_directories(dir);
  testing::Line trunk, branch;
  for (int i = 0; i < 20; ++i) {
    trunk.p.emplace_back(0, 0, 0.5 * i);  // cm
    trunk.r.push_back(0.6);
    branch.p.emplace_back(0.3 * i, 0, 9.5 + 0.3 * i);
    branch.r.push_back(0.3);
  }
  testing::WriterOptions o;
  o.encoding = testing::Encoding::appended_raw;
  o.compress = true;
  std::ofstream(dir / "cl.vtp", std::ios::binary) << testing::write_vtp({trunk, branch}, o);
  const std::string scene = R"({
    "format": "cathlab-scene", "version": 1, "name": "imported",
    "vessels": [ {"name": "vmr", "import": {"file": "cl.vtp", "units": "cm", "resample_mm": 2}} ],
    "access": {"position_mm": [0, 0, 5], "direction": [0, 0, 1]}
  })";
  std::ofstream(dir / "scene.json") << scene;
  const vessel::Scene sc = vessel::build_scene(load_scene_file(dir / "scene.json"));
  ASSERT_EQ(sc.tree.size(), 2);
  EXPECT_EQ(sc.tree.vessel(1).name, "vmr_1");
  EXPECT_EQ(sc.tree.vessel(1).parent, 0);
  EXPECT_NEAR(sc.tree.vessel(0).r_max_m, 0.006, 1e-12);
  EXPECT_NEAR(sc.tree.vessel(0).length_m, 0.095, 1e-9);
  // without units: the error says so
  std::ofstream(dir / "nounits.json") << R"({"format": "cathlab-scene", "version": 1, "name": "x",
    "vessels": [{"name": "v", "import": {"file": "cl.vtp"}}], "access": {"position_mm": [0,0,5], "direction": [0,0,1]}})";
  try {
    (void)load_scene_file(dir / "nounits.json");
    FAIL();
  } catch (const vessel::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vessels[0].import.units: required"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(SceneJson, ErrorsNameTheFieldOrLine) {
  const std::string head = R"({"format": "cathlab-scene", "version": 1, "name": "t", )";
  const std::string access = R"("access": {"position_mm": [0, 0, 5], "direction": [0, 0, 1]})";
  const std::string tube = R"({"name": "tube", "points_mm": [[0,0,0],[0,0,100]], "radii_mm": [4, 4]})";
  EXPECT_EQ(error_of(head + R"("vessels": [)" + tube + "], " + access + "}"), "");

  std::string e = error_of("{\n  \"format\": \"cathlab-scene\",\n  \"version\": 1,,\n}");
  EXPECT_NE(e.find("s.json:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax error"), std::string::npos) << e;

  e = error_of(head + R"("vessels": [{"name": "tube", "points_mm": [[0,0,0],[0,0,100]], "radii_mm": [4, -1]}], )" +
               access + "}");
  EXPECT_NE(e.find("s.json: vessels[0].radii_mm[1]: must be > 0"), std::string::npos) << e;

  e = error_of(head + R"("vessels": [{"name": "tube", "points_mm": [[0,0,0],[0,0]], "radii_mm": [4, 4]}], )" + access +
               "}");
  EXPECT_NE(e.find("vessels[0].points_mm[1]: expected [x, y, z]"), std::string::npos) << e;

  e = error_of(head + R"("vessels": [{"name": "tube", "radius_mm": 3, "points_mm": [[0,0,0],[0,0,1]], "radii_mm": [4, 4]}], )" +
               access + "}");
  EXPECT_NE(e.find("vessels[0].radius_mm: unknown field"), std::string::npos) << e;

  e = error_of(head + R"("vessels": [)" + tube + "]}");
  EXPECT_NE(e.find("access: required field missing"), std::string::npos) << e;

  e = error_of(head + R"("vessels": [)" + tube + R"(], "access": {"position_mm": [30, 0, 5], "direction": [0, 0, 1]}})");
  EXPECT_NE(e.find("access.position: lies 26.00 mm outside every vessel"), std::string::npos) << e;

  e = error_of(head + R"("vessels": [)" + tube + "], " + access + R"(, "c_arm": {"lao_deg": "thirty"}})");
  EXPECT_NE(e.find("c_arm.lao_deg: expected a number"), std::string::npos) << e;

  e = error_of(R"({"format": "cathlab-scene", "version": 2, "name": "t"})");
  EXPECT_NE(e.find("version: only version 1"), std::string::npos) << e;

  EXPECT_THROW((void)load_scene("builtin:nope"), vessel::Error);
  EXPECT_EQ(load_scene("builtin:y_tube").name, "y_tube");
}

}  // namespace
}  // namespace cathlab::vesselio
