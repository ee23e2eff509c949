// catheters — the few catheters the trainer offers until nav's catheter library lands: a
// straight 5 F shaft, an angled (vertebral-like) tip and a Cobra-like two-curve head. Head
// dimensions are estimates (no published head geometry in REFERENCES.md, its section 6); the
// shaft is the 5 F section of the nav tests (OD 1.667 mm = Fr/3, REFERENCES 1.1; E 500 MPa, 1.3).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cathlab/nav/catheter.hpp"

namespace cathlab::session {

std::vector<std::string> catheter_names();
// throws std::invalid_argument listing the known names
nav::CatheterDef builtin_catheter(std::string_view name, double length_m = 1.0);

}  // namespace cathlab::session
