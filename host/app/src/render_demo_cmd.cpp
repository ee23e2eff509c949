// cathlab render-demo — the image side of the trainer on a synthetic arch: renders a scripted
// session to PNG frames and a JSON summary (temporary, until `cathlab run --headless` lands).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <chrono>

#include "cathlab/present/presenter.hpp"
#include "cathlab/render/fluoroscope.hpp"
#include "cathlab/render/scenes.hpp"
#include "cathlab/render_io/headless.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

// plays the script in a window in real time (the headless run has written the files already)
void play(const render::Anatomy& arch, const std::vector<render_io::ScriptFrame>& script,
          const render_io::HeadlessOptions& opt) {
  present::Presenter win("cathlab render-demo", opt.width, opt.height);
  std::printf("  window           %dx%d on SDL driver '%s'\n", opt.width, opt.height, win.driver().c_str());
  render::Fluoroscope fluoro(arch, opt.width, opt.height, opt.fluoro);
  const auto start = std::chrono::steady_clock::now();
  for (const auto& f : script) {
    render::FrameInput in;
    in.t_s = f.t_s;
    in.catheter = &f.catheter;
    in.carm = f.carm;
    in.fluoro_pedal = f.fluoro_pedal;
    in.inject = f.inject;
    in.roadmap = f.roadmap;
    in.inserted_length_m = f.inserted_length_m;
    in.tip_wall_force_n = f.tip_wall_force_n;
    in.link = f.link;
    win.show(fluoro.render(in));
    for (const auto& ev : win.poll()) {
      if (ev.action == present::Action::kQuit) return;
    }
    std::this_thread::sleep_until(start + std::chrono::duration<double>(f.t_s + 1.0 / 15.0));
  }
}

}  // namespace

int render_demo_main(int argc, char** argv) {
  render_io::HeadlessOptions opt;
  opt.out_dir = "render-demo";
  int frames = 90;
  bool window = false;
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
    } else if (std::strcmp(argv[i], "--window") == 0) {
      window = true;
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf("usage: cathlab render-demo [--out DIR] [--frames N] [--size PX] [--every K] [--window]\n"
                  "  --window  also play the frames in an SDL window at 15 frames/s (Esc quits)\n");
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
    if (window) play(arch, script, opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render-demo: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace cathlab::app
