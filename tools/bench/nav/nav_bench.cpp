// Google Benchmarks of one navigation step (feed + place + relax + report).
//   ArchStep: 5 F Cobra from the femoral access of builtin aortic_arch_I at the default settings,
//             parked with the head in the iliac/aorta, alternating +0.5 / -0.5 mm pushes.
//   ArchPush: the same, every step +0.5 mm (200 repetitions advance it 100 mm from the depth).
//   Full1m:   a 5 F catheter with 1 mm elements over its whole 1.2 m, 1 m inserted in a straight
//             1.3 m tube (1000 active elements), alternating +0.5 / -0.5 mm pushes.
//   Full1mPush: the same, every step +0.5 mm (1 m to 1.1 m over the repetitions).
// Each repetition is one step (Iterations(1)), so median and p99 are per-step figures. The
// alternation lives across repetitions (each repetition is a fresh call of the function: a local
// sign would restart at +1 and turn "alternating" into "pushing", as it did before).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "bench_states.hpp"
#include "cathlab/stats/percentiles.hpp"

namespace {

using namespace cathlab;

double p99(const std::vector<double>& v) { return stats::quantile(v, 0.99); }

nav::Engine& arch_engine(double inserted_m) {
  static std::unique_ptr<nav::Engine> eng;
  static double at = -1.0;
  if (!eng || at != inserted_m) {
    eng = bench::make_arch_engine(inserted_m);
    at = inserted_m;
  }
  return *eng;
}

void arch_steps(benchmark::State& state, bool alternate) {
  nav::Engine& eng = arch_engine(static_cast<double>(state.range(0)) * 1e-3);
  static double sign = 1.0;
  int iters = 0, bad = 0;
  for (auto _ : state) {
    const nav::StepReport& r = eng.step(alternate ? sign * 0.5e-3 : 0.5e-3, 0.0);
    if (alternate) sign = -sign;
    iters += r.newton_iterations;
    bad += !r.ok;
    benchmark::DoNotOptimize(r.tip_W);
  }
  state.counters["newton_its"] = iters;
  state.counters["not_ok"] = bad;
  state.counters["nodes"] = eng.node_count() - eng.first_node();
}
void ArchStep(benchmark::State& state) { arch_steps(state, true); }
void ArchPush(benchmark::State& state) { arch_steps(state, false); }
BENCHMARK(ArchStep)->Arg(80)->Arg(150)->Iterations(1)->Repetitions(200)->ReportAggregatesOnly(true)
    ->ComputeStatistics("p99", p99)->Unit(benchmark::kMillisecond);
BENCHMARK(ArchPush)->Arg(80)->Arg(150)->Iterations(1)->Repetitions(200)->ReportAggregatesOnly(true)
    ->ComputeStatistics("p99", p99)->Unit(benchmark::kMillisecond);

void full_steps(benchmark::State& state, bool alternate, bool fresh) {
  static std::unique_ptr<nav::Engine> eng;
  if (fresh) eng.reset();
  if (!eng) eng = bench::make_full1m_engine();
  static double sign = 1.0;
  for (auto _ : state) {
    const nav::StepReport& r = eng->step(alternate ? sign * 0.5e-3 : 0.5e-3, 0.0);
    if (alternate) sign = -sign;
    benchmark::DoNotOptimize(r.tip_W);
  }
  state.counters["nodes"] = eng->node_count() - eng->first_node();
}
void Full1m(benchmark::State& state) { full_steps(state, true, false); }
// a fresh engine at 1 m for the pushing run (Full1m's may have been left at any depth)
void Full1mPush(benchmark::State& state) {
  static bool first = true;
  full_steps(state, false, first);
  first = false;
}
BENCHMARK(Full1m)->Iterations(1)->Repetitions(200)->ReportAggregatesOnly(true)->ComputeStatistics("p99", p99)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(Full1mPush)->Iterations(1)->Repetitions(200)->ReportAggregatesOnly(true)->ComputeStatistics("p99", p99)
    ->Unit(benchmark::kMillisecond);

}  // namespace
