// catheter_json — catheter definition files (data/catheters/*.json; schema in docs/nav.md).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "cathlab/nav/catheter.hpp"

namespace cathlab::navio {

// parse a catheter file's text; throws nav::Error "<source>: <field>: <problem>"
nav::CatheterDef parse_catheter_json(std::string_view text, const std::string& source = "catheter");
nav::CatheterDef load_catheter_file(const std::filesystem::path& path);

// a path to a .json file, or a library name looked up in catheter_dirs()
nav::CatheterDef load_catheter(std::string_view spec);

// where library names are looked up: $CATHLAB_CATHETERS if set, then the source tree's
// data/catheters
std::vector<std::filesystem::path> catheter_dirs();
// library names (file stems) found in catheter_dirs(), sorted
std::vector<std::string> catheter_names();

}  // namespace cathlab::navio
