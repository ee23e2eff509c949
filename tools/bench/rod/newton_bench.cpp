// one Newton iteration of the rod solver: assemble (energy, gradient, block-tridiagonal
// Hessian) + block Cholesky + solve, on a bent and twisted state, for n = 100, 1000, 10000.
// O(n) shows as a constant time per element across n (fit the exponent from the three rows).
#include <benchmark/benchmark.h>

#include "cathlab/rod/solver.hpp"
#include <string>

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
  // what newton() does: rhs = -gradient, then factor_solve (the forward substitution inside
  // the factor's pass)
  for (auto _ : state) {
    const double e = assemble(m, d, 1.0, true);
    for (int i = 1; i <= n; ++i) d.rhs[i] = -d.grad[i];
    const bool ok = d.hess.factor_solve(1, n, sp, sr, d.rhs, d.step);
    benchmark::DoNotOptimize(e);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(d.step[n].data());
  }
  state.SetComplexityN(n);
  state.SetLabel(std::string(variant_name(v)) + " " + element_kernel());
  state.counters["ns_per_element"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// the same split into its stages at n = 1000, to see where the time goes
void BM_Assemble(benchmark::State& state) {
  RodModel m;
  RodData d;
  setup(static_cast<int>(state.range(0)), static_cast<Variant>(state.range(1)), m, d);
  for (auto _ : state) benchmark::DoNotOptimize(assemble(m, d, 1.0, true));
  state.SetLabel(std::string(variant_name(m.variant)) + " " + element_kernel());
}
// the bench state's midpoint Hessian with the shift that makes it factor
struct FactorState {
  RodModel m;
  RodData d;
  int n = 0;
  double sp = 0.0, sr = 0.0;
  explicit FactorState(int n_) : n(n_) {
    setup(n, Variant::midpoint, m, d);
    find_shift(m, d, sp, sr);
  }
};

// factor + solve of the bench state's shifted Hessian, `step` being one of the two ways
template <class Step>
void factor_solve_bench(benchmark::State& state, Step step) {
  FactorState f(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    step(f);
    benchmark::DoNotOptimize(f.d.step[f.n].data());
  }
  state.SetLabel(element_kernel());
}
void BM_FactorSolve(benchmark::State& state) {
  factor_solve_bench(state, [](FactorState& f) {
    benchmark::DoNotOptimize(f.d.hess.factor(1, f.n, f.sp, f.sr));
    f.d.hess.solve(1, f.n, f.d.grad, f.d.step);
  });
}
// the same with the forward substitution fused into the factor (BlockTridiag::factor_solve)
void BM_FactorSolveFused(benchmark::State& state) {
  factor_solve_bench(state, [](FactorState& f) {
    benchmark::DoNotOptimize(f.d.hess.factor_solve(1, f.n, f.sp, f.sr, f.d.grad, f.d.step));
  });
}

// factor and solve apart (the partitioned factor's two halves)
void BM_Factor(benchmark::State& state) {
  FactorState f(static_cast<int>(state.range(0)));
  RodData& d = f.d;
  const int n = f.n;
  const double sp = f.sp, sr = f.sr;
  for (auto _ : state) benchmark::DoNotOptimize(d.hess.factor(1, n, sp, sr));
  state.SetLabel(element_kernel());
}
void BM_Solve(benchmark::State& state) {
  FactorState f(static_cast<int>(state.range(0)));
  RodData& d = f.d;
  const int n = f.n;
  d.hess.factor(1, n, f.sp, f.sr);
  for (auto _ : state) {
    d.hess.solve(1, n, d.grad, d.step);
    benchmark::DoNotOptimize(d.step[n].data());
  }
  state.SetLabel(element_kernel());
}

// what the navigation loop does per frame: a small load change, Newton from the last
// equilibrium. n = 1000 midpoint cantilever bent by a tip force P L^2/EI = 2, the force
// alternating by +-1 % each step; with and without the position relaxation of the line
// search. Counters: iterations and factorizations per re-solve.
void BM_Resolve(benchmark::State& state) {
  const int n = 1000;
  RodModel m = test::straight_rod(n, Variant::midpoint, 1.0, 1.0, 1e8);
  RodData d;
  make_data(m, d);
  d.force.back() = Vec3(0, -2.0, 0);
  SolverSettings s;
  s.load_steps = 4;
  solve(m, d, s);
  s.relax_positions = state.range(0) != 0;
  double its = 0.0, facts = 0.0, runs = 0.0;
  bool ok = true;
  for (auto _ : state) {
    d.force.back().y() = (static_cast<int>(runs) % 2 == 0) ? -2.02 : -2.0;
    const Status st = newton(m, d, s, 1.0);
    ok = ok && st.converged;
    its += st.iterations;
    facts += st.factorizations;
    runs += 1.0;
  }
  state.counters["iterations"] = its / runs;
  state.counters["factorizations"] = facts / runs;
  state.SetLabel(std::string(s.relax_positions ? "relax" : "plain") + (ok ? "" : " NOT CONVERGED"));
}

constexpr int kPaper = static_cast<int>(Variant::paper), kMid = static_cast<int>(Variant::midpoint);

BENCHMARK(BM_NewtonIteration)
    ->ArgsProduct({{100, 1000, 10000}, {kPaper, kMid}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Assemble)->ArgsProduct({{1000}, {kPaper, kMid}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FactorSolve)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FactorSolveFused)->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Factor)->Arg(200)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Solve)->Arg(200)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Resolve)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace
