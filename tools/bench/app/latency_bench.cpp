// rig-frame -> pixels latency of the trainer loop: a simulated rig on a pty streams the demo's
// push at 1 kHz through the rig Link; the session solves on its physics thread and forms frames.
// One latency sample = (frame finished) - (host arrival of the newest rig sample in the shown
// step), for frames that show a moved target. Reported as counters (ms): p50, p99, max; also the
// engine step and the image formation. Runs the real-time loop, so each case takes ~4 s.
//
//   paced   frames at 15 Hz (the fluoro pulse rate): what the trainee sees
//   unpaced frames back to back: the pipeline alone, without the wait for the next pulse
#include <chrono>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/session/session.hpp"

namespace {

using namespace cathlab;

void run(benchmark::State& state, bool paced, int size) {
  for (auto _ : state) {
    session::SessionConfig cfg;
    cfg.width = cfg.height = size;
    cfg.pace_frames = paced;
    cfg.png_every = 0;
    rig::SimRigConfig sc;
    rig::SimRig sim(sc);
    const auto cal = rig::nominal_calibration(rig::device_info(sc.device));
    // up the descending aorta at 24 mm/s under fluoro, 4 s
    auto motion = std::make_shared<rig::ScriptMotion>(rig::parse_motion_script("4.0 24 0 f\n"), cal.insertion.scale,
                                                      cal.twist.scale);
    cfg.frames = paced ? 60 : 0;
    sim.set_motion(motion);
    sim.start();
    rig::LinkConfig lc;
    lc.open = rig::port_opener({sim.port_path(), rig::PortKind::kPosix});
    rig::Link link(lc);
    // unpaced: stop after 4 s of frames via a front end that quits
    struct Timer final : session::FrontEnd {
      std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
      void show(const render::Image&) override {}
      std::vector<session::UserInput> poll() override {
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(4)) return {{session::Command::kQuit, true}};
        return {};
      }
    } timer;
    const auto res = session::run_live(cfg, link, cal, &timer);
    sim.stop();
    const auto& m = res.metrics;
    state.SetIterationTime(m.duration_s);
    state.counters["lat_p50_ms"] = m.latency_ms.p50;
    state.counters["lat_p99_ms"] = m.latency_ms.p99;
    state.counters["lat_max_ms"] = m.latency_ms.max;
    state.counters["lat_n"] = static_cast<double>(m.latency_ms.n);
    state.counters["step_p50_ms"] = m.step_ms.p50;
    state.counters["step_p99_ms"] = m.step_ms.p99;
    state.counters["image_p50_ms"] = m.render_ms.p50;
    state.counters["image_p99_ms"] = m.render_ms.p99;
    state.counters["frames"] = static_cast<double>(m.frames);
    state.counters["lost"] = static_cast<double>(m.link.lost);
  }
}

void BM_RigToPixelsPaced512(benchmark::State& s) { run(s, true, 512); }
void BM_RigToPixelsUnpaced512(benchmark::State& s) { run(s, false, 512); }
void BM_RigToPixelsUnpaced1024(benchmark::State& s) { run(s, false, 1024); }
BENCHMARK(BM_RigToPixelsPaced512)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RigToPixelsUnpaced512)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RigToPixelsUnpaced1024)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
