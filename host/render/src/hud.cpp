// hud — four corner blocks: doses top-left, device top-right, geometry bottom-left, state
// bottom-right; the wall-force warning turns red and flashes nothing (deterministic frames).
#include "cathlab/render/hud.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "cathlab/render/font.hpp"

namespace cathlab::render {

const char* to_string(LinkStatus s) {
  switch (s) {
    case LinkStatus::kNone: return "NO RIG";
    case LinkStatus::kSimulated: return "SIMULATED";
    case LinkStatus::kConnected: return "LINKED";
    case LinkStatus::kStale: return "STALE";
    case LinkStatus::kLost: return "LOST";
  }
  return "?";
}

void draw_hud(Image& img, const HudState& h) {
  const int scale = std::max(1, img.width / 400);
  const int line = (kGlyphHeight + 4) * scale;
  const int margin = 4 * scale;
  const Rgba text{220, 220, 200, 255};
  const Rgba amber{255, 190, 60, 255};
  const Rgba red{255, 60, 50, 255};
  const Rgba green{120, 230, 120, 255};
  char buf[64];
  auto right = [&](int y, const char* s, Rgba c) {
    draw_text(img, img.width - margin - text_width(s, scale), y, s, c, scale);
  };

  // top left: fluoro time and contrast
  const int minutes = static_cast<int>(h.fluoro_time_s / 60.0);
  std::snprintf(buf, sizeof buf, "FLUORO %02d:%04.1f", minutes, h.fluoro_time_s - 60.0 * minutes);
  draw_text(img, margin, margin, buf, text, scale);
  std::snprintf(buf, sizeof buf, "CONTRAST %.1f ML", h.contrast_used_m3 * 1e6);
  draw_text(img, margin, margin + line, buf, h.injecting ? amber : text, scale);

  // top right: catheter
  std::snprintf(buf, sizeof buf, "INSERTED %.0f MM", h.inserted_length_m * 1e3);
  right(margin, buf, text);
  const bool warn = h.tip_wall_force_n > h.tip_force_warning_n;
  std::snprintf(buf, sizeof buf, warn ? "TIP FORCE %.2f N !" : "TIP FORCE %.2f N", h.tip_wall_force_n);
  right(margin + line, buf, warn ? red : text);

  // bottom left: geometry
  const double lao = h.lao_rad * 180.0 / M_PI, cra = h.cranial_rad * 180.0 / M_PI;
  std::snprintf(buf, sizeof buf, "%s %.0f  %s %.0f", lao >= 0.0 ? "LAO" : "RAO", std::abs(lao),
                cra >= 0.0 ? "CRA" : "CAU", std::abs(cra));
  draw_text(img, margin, img.height - margin - 2 * line + 4 * scale, buf, text, scale);
  std::snprintf(buf, sizeof buf, "FIELD %.0f CM", h.field_m * 100.0);
  draw_text(img, margin, img.height - margin - line + 4 * scale, buf, text, scale);

  // bottom right: state and rig link
  right(img.height - margin - 2 * line + 4 * scale, h.live ? (h.roadmap ? "FLUORO ROADMAP" : "FLUORO") : "LIH",
        h.live ? amber : text);
  if (!h.rig_fault.empty()) right(img.height - margin - 3 * line + 4 * scale, h.rig_fault.c_str(), red);
  std::snprintf(buf, sizeof buf, "RIG %s", to_string(h.link));
  const bool link_ok = h.link == LinkStatus::kConnected || h.link == LinkStatus::kSimulated;
  right(img.height - margin - line + 4 * scale, buf, link_ok ? green : red);
}

}  // namespace cathlab::render
