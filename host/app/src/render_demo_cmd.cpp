// cathlab render-demo — the image side of the trainer on a synthetic arch: renders a scripted
// session to PNG frames and a JSON summary (temporary, until `cathlab run --headless` lands).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "cathlab/render/scenes.hpp"
#include "cathlab/render_io/headless.hpp"
#include "command.hpp"

namespace cathlab::app {

int render_demo_main(int argc, char** argv) {
  render_io::HeadlessOptions opt;
  opt.out_dir = "render-demo";
  int frames = 90;
  for (int i = 0; i < argc; ++i) {
    const bool has = i + 1 < argc;
    if (std::strcmp(argv[i], "--out") == 0 && has) {
      opt.out_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--frames") == 0 && has) {
      frames = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--size") == 0 && has) {
      opt.width = opt.height = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--every") == 0 && has) {
      opt.png_every = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: cathlab render-demo [--out DIR] [--frames N] [--size PX] [--every K]\n");
      return 0;
    } else {
      std::fprintf(stderr, "render-demo: unknown option '%s'\n", argv[i]);
      return 2;
    }
  }
  if (frames < 1) {
    std::fprintf(stderr, "render-demo: --frames must be positive\n");
    return 2;
  }
  try {
    const render::Anatomy arch = render::synthetic_arch();
    const auto script = render_io::arch_demo_script(arch, frames);
    const auto res = render_io::run_headless(arch, script, opt);
    std::printf("render-demo: %d frames (%d PNG) at %dx%d in %s\n", res.frames, res.pngs, opt.width, opt.height,
                opt.out_dir.c_str());
    std::printf("  image formation  mean %.2f ms  max %.2f ms per frame\n", res.render_ms_mean, res.render_ms_max);
    std::printf("  summary          %s\n", res.summary_path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render-demo: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace cathlab::app
