// render — image formation per frame at 512^2 and 1024^2 on the synthetic arch.
//
//   Frame/N            fixed pose, catheter moving, no contrast (the usual fluoro frame)
//   FrameContrast/N    the same during a bolus (the whole left carotid and its downstream opacified)
//   FrameAllVessels/N  worst case: every vessel of the arch opacified (injection in the ascending aorta)
//   PoseChange/N       the C-arm moves every frame: background formed again each frame
//   Background/N       the background alone
//   SessionLatency/N   the 90-frame demo session (AP, LIH, rotation to LAO 30, bolus, roadmap):
//                      per-frame pose-to-pixels time of render(), median and p99 as counters
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "cathlab/render/fluoroscope.hpp"
#include "cathlab/render/scenes.hpp"
#include "cathlab/stats/percentiles.hpp"

namespace {

using namespace cathlab::render;

struct Setup {
  Anatomy arch = synthetic_arch();
  std::vector<Eigen::Vector3d> path = arch_to_lcca_path(arch);
  double path_len = 0.0;
  Setup() {
    for (std::size_t i = 1; i < path.size(); ++i) path_len += (path[i] - path[i - 1]).norm();
  }
};

CArmPose view() {
  CArmPose p;
  p.lao_rad = 30.0 * M_PI / 180.0;
  p.isocentre_m = {0.0, -0.01, 0.09};
  return p;
}

void run(benchmark::State& state, int mode) {
  static Setup s;
  const int n = static_cast<int>(state.range(0));
  Fluoroscope f(s.arch, n, n);
  FrameInput in;
  in.carm = view();
  in.fluoro_pedal = true;
  CatheterPose cath = catheter_along(s.path, s.path_len - 0.12);
  in.catheter = &cath;
  if (mode == 1 || mode == 2) {
    CatheterPose at;  // inject from a tip in the LCCA, or in the ascending aorta
    at.nodes_m = {Eigen::Vector3d(0, 0, 0), mode == 1 ? s.arch.vessels[5].centreline_m[4] : s.arch.vessels[0].centreline_m[1]};
    FrameInput inj = in;
    inj.catheter = &at;
    inj.inject = true;
    f.render(inj);
    in.inject = true;
    in.t_s = 1.2;  // bolus front through everything downstream, still injecting
  }
  f.render(in);
  int k = 0;
  std::int64_t pixels = 0;
  for (auto _ : state) {
    ++k;
    if (mode != 1 && mode != 2) in.t_s += 1.0 / 30.0;
    if (mode == 3) in.carm.lao_rad = view().lao_rad + 0.002 * (k % 50);
    cath = catheter_along(s.path, s.path_len - 0.12 - 0.0005 * (k % 40));
    benchmark::DoNotOptimize(f.render(in).rgba.data());
    pixels += f.stats().splat_pixels;
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["splat_px"] = static_cast<double>(pixels) / std::max<std::int64_t>(1, state.iterations());
}

void Frame(benchmark::State& st) { run(st, 0); }
void FrameContrast(benchmark::State& st) { run(st, 1); }
void FrameAllVessels(benchmark::State& st) { run(st, 2); }
void PoseChange(benchmark::State& st) { run(st, 3); }

void Background(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const BodyModel body = default_body();
  const CArm carm(view(), n, n);
  std::vector<float> tau(static_cast<std::size_t>(n) * n);
  for (auto _ : state) {
    form_background(carm, body, tau.data());
    benchmark::DoNotOptimize(tau.data());
  }
}

void SessionLatency(benchmark::State& state) {
  static Setup s;
  const int n = static_cast<int>(state.range(0));
  std::vector<double> ms;
  const auto path = s.path;
  for (auto _ : state) {
    state.PauseTiming();
    Fluoroscope f(s.arch, n, n);
    state.ResumeTiming();
    for (int k = 0; k < 90; ++k) {
      const double u = k / 89.0;
      const CatheterPose cath = catheter_along(path, 0.22 + (s.path_len - 0.36) * std::min(1.0, u / 0.5));
      FrameInput in;
      in.t_s = k / 15.0;
      in.catheter = &cath;
      in.carm = view();
      in.carm.lao_rad = u >= 0.4 ? view().lao_rad : 0.0;
      in.fluoro_pedal = !(u >= 0.30 && u < 0.36);
      in.inject = u >= 0.52 && u < 0.62;
      in.roadmap = u >= 0.8;
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(f.render(in).rgba.data());
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  const cathlab::stats::Percentiles p = cathlab::stats::percentiles(ms);
  state.counters["p50_ms"] = p.p50;
  state.counters["p99_ms"] = p.p99;
  state.counters["max_ms"] = p.max;
}

}  // namespace

BENCHMARK(SessionLatency)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(Frame)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(FrameContrast)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(FrameAllVessels)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(PoseChange)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(Background)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
