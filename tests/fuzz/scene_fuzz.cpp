// fuzz target "scene": scene JSON text -> SceneDef (vesselio) -> built Scene (vessel). Bad input
// may only end in vessel::Error; any other exception escapes and libFuzzer reports it. Relative
// .vtp paths resolve in a directory that does not exist (the importer has its own target).
// A scene that builds must survive its own writer: scene_to_json, parsed back, builds again
// with the same vessel count.
#include <cstdint>
#include <string_view>

#include "cathlab/vessel/error.hpp"
#include "cathlab/vessel/scene.hpp"
#include "cathlab/vesselio/scene_json.hpp"
#include "fuzz_check.hpp"

using namespace cathlab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  vessel::SceneDef def;
  try {
    def = vesselio::parse_scene_json(text, "/nonexistent/cathlab-fuzz", "fuzz");
  } catch (const vessel::Error&) {
    return 0;
  }
  vessel::Scene scene;
  try {
    scene = vessel::build_scene(def);
  } catch (const vessel::Error&) {
    return 0;
  }
  const std::string again = vesselio::scene_to_json(def);
  const vessel::SceneDef def2 = vesselio::parse_scene_json(again, "/nonexistent/cathlab-fuzz", "fuzz-again");
  const vessel::Scene scene2 = vessel::build_scene(def2);
  FUZZ_CHECK(scene2.tree.size() == scene.tree.size());
  return 0;
}
