// script — the move scripts of `cathlab sim` (one command per line; grammar in docs/nav.md):
//   push 2.5 mm | pull 1 mm | twist 0.5 rad | twist -30 deg | hold
//   <command> x N                 repeat one command N times
//   ramp push 20 mm in 8          the total cut into N equal steps (also twist, pull)
//   repeat N ... end              repeat a block (blocks nest)
//   reset 40 mm [3.6 rad]         back to the sheath, fed to that length and twist
//   # comment
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace cathlab::navio {

struct Move {
  enum class Kind { step, reset };
  Kind kind = Kind::step;
  double push_m = 0.0;    // step: insertion increment; reset: inserted length [m]
  double twist_rad = 0.0; // step: twist increment; reset: twist [rad]
  int line = 0;           // script line it came from (1-based)
};

// expands the script into moves; throws std::runtime_error "<source>:<line>: <problem>"
std::vector<Move> parse_script(std::string_view text, const std::string& source = "script");

}  // namespace cathlab::navio
