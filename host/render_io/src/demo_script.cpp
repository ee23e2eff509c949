// demo_script — the synthetic session of `cathlab render-demo` (see headless.hpp).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathlab/render/scenes.hpp"
#include "cathlab/render_io/headless.hpp"

namespace cathlab::render_io {

std::vector<ScriptFrame> arch_demo_script(const render::Anatomy& arch, int frames, double fps) {
  if (frames < 1) throw std::invalid_argument("demo.frames: must be >= 1");
  if (!(fps > 0.0)) throw std::invalid_argument("demo.fps: must be positive");
  const auto path = render::arch_to_lcca_path(arch);
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  const double s_start = 0.22, s_end = total - 0.135;  // lower thorax -> 4 cm into the LCCA
  std::vector<ScriptFrame> out;
  for (int k = 0; k < frames; ++k) {
    const double u = frames > 1 ? static_cast<double>(k) / (frames - 1) : 0.0;
    ScriptFrame f;
    f.t_s = k / fps;
    const double adv = std::min(1.0, u / 0.5);
    // on the roadmap the catheter advances another 2 cm, dark on the white vessel
    const double tip_s = s_start + (s_end - s_start) * (0.5 - 0.5 * std::cos(M_PI * adv)) +
                         0.02 * std::clamp((u - 0.8) / 0.2, 0.0, 1.0);
    f.catheter = render::catheter_along(path, tip_s);
    f.carm.isocentre_m = {0.0, -0.01, 0.09};
    f.carm.field_m = 0.25;
    f.carm.lao_rad = u >= 0.4 ? 30.0 * M_PI / 180.0 : 0.0;
    f.fluoro_pedal = !(u >= 0.30 && u < 0.36);
    f.inject = u >= 0.52 && u < 0.62;
    f.roadmap = u >= 0.80;
    f.inserted_length_m = 0.40 + tip_s;  // sheath to the start of the path, then the path
    f.tip_wall_force_n = 0.05 + 0.03 * std::sin(7.0 * u) + ((u > 0.44 && u < 0.5) ? 0.6 : 0.0);
    f.link = render::LinkStatus::kSimulated;
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace cathlab::render_io
