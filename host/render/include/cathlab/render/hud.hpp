// hud — the text overlay of the fluoroscope monitor, drawn in the dark corners outside the
// circular field with the bitmap font.
#pragma once

#include <string>

#include "cathlab/render/image.hpp"

namespace cathlab::render {

enum class LinkStatus { kNone, kSimulated, kConnected, kStale, kLost };

const char* to_string(LinkStatus s);

struct HudState {
  double fluoro_time_s = 0.0;
  double contrast_used_m3 = 0.0;
  double inserted_length_m = 0.0;
  double tip_wall_force_n = 0.0;
  double tip_force_warning_n = 0.5;  // warning threshold [N]
  LinkStatus link = LinkStatus::kNone;
  std::string rig_fault;  // the rig's own fault report (e.g. "RIG FAULT ENC ERR"); "" = none
  bool live = false;      // fluoro pedal pressed (else last image hold)
  bool roadmap = false;   // subtracted roadmap shown
  bool injecting = false;
  double lao_rad = 0.0, cranial_rad = 0.0;
  double field_m = 0.25;
};

void draw_hud(Image& img, const HudState& hud);

}  // namespace cathlab::render
