// tube_session — the small headless session the session tests start from: the straight tube, a
// straight catheter, 64 px frames, no PNG files. Each test sets what it varies on top.
#pragma once

#include "cathlab/session/session.hpp"

namespace cathlab::session::testing {

inline SessionConfig tube_session(double catheter_length_m) {
  SessionConfig cfg;
  cfg.scene = "builtin:straight_tube";
  cfg.catheters = {"straight"};
  cfg.catheter_length_m = catheter_length_m;
  cfg.width = cfg.height = 64;
  cfg.png_every = 0;
  return cfg;
}

}  // namespace cathlab::session::testing
