// one Newton iteration of the rod solver: assemble (energy, gradient, block-tridiagonal
// Hessian) + block Cholesky + solve, on a bent and twisted state, for n = 100, 1000, 10000.
// O(n) shows as a constant time per element across n (fit the exponent from the three rows).
#include <benchmark/benchmark.h>

#include "cathlab/rod/solver.hpp"
#include "helical_state.hpp"

namespace {

using namespace cathlab::rod;
using bench::find_shift;
using bench::setup;

void BM_NewtonIteration(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Variant v = static_cast<Variant>(state.range(1));
  RodModel m;
  RodData d;
  setup(n, v, m, d);
  double sp = 0.0, sr = 0.0;
  find_shift(m, d, sp, sr);
  for (auto _ : state) {
    const double e = assemble(m, d, 1.0, true);
    const bool ok = d.hess.factor(1, n, sp, sr);
    for (int i = 1; i <= n; ++i) d.rhs[i] = -d.grad[i];
    d.hess.solve(1, n, d.rhs, d.step);
    benchmark::DoNotOptimize(e);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(d.step[n].data());
  }
  state.SetComplexityN(n);
  state.SetLabel(variant_name(v));
  state.counters["ns_per_element"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// the same split into its stages at n = 1000, to see where the time goes
void BM_Assemble(benchmark::State& state) {
  RodModel m;
  RodData d;
  setup(static_cast<int>(state.range(0)), static_cast<Variant>(state.range(1)), m, d);
  for (auto _ : state) benchmark::DoNotOptimize(assemble(m, d, 1.0, true));
  state.SetLabel(variant_name(m.variant));
}
void BM_FactorSolve(benchmark::State& state) {
  RodModel m;
  RodData d;
  const int n = static_cast<int>(state.range(0));
  setup(n, Variant::midpoint, m, d);
  double sp = 0.0, sr = 0.0;
  find_shift(m, d, sp, sr);
  for (auto _ : state) {
    benchmark::DoNotOptimize(d.hess.factor(1, n, sp, sr));
    d.hess.solve(1, n, d.grad, d.step);
    benchmark::DoNotOptimize(d.step[n].data());
  }
}

constexpr int kPaper = static_cast<int>(Variant::paper), kMid = static_cast<int>(Variant::midpoint);

BENCHMARK(BM_NewtonIteration)
    ->ArgsProduct({{100, 1000, 10000}, {kPaper, kMid}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Assemble)->ArgsProduct({{1000}, {kPaper, kMid}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FactorSolve)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace
