// scene_json — the scene file format (JSON, schema in docs/vessel.md): read, write, resolve.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "cathlab/vessel/scene.hpp"

namespace cathlab::vesselio {

// parse scene JSON text; relative .vtp paths resolve against base_dir. Errors are
// vessel::Error "<source>: <field path>: <problem>" (or "<source>:<line>:<col>: ..." for syntax)
vessel::SceneDef parse_scene_json(std::string_view text, const std::filesystem::path& base_dir,
                                  const std::string& source = "scene");
vessel::SceneDef load_scene_file(const std::filesystem::path& path);

// "builtin:NAME" or a path to a scene file
vessel::SceneDef load_scene(std::string_view spec);

// the scene as JSON (mm, degrees), readable back by parse_scene_json
std::string scene_to_json(const vessel::SceneDef& def);

}  // namespace cathlab::vesselio
