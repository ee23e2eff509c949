// vessel benchmarks: one wall query (nearest point + potential, gradient, Hessian) per catheter
// node, for synthetic trees of 1, 10, 100 (and 1000) vessels and the aortic arch scene.
// Cold: no hint. Warm: each node carries the hint of its previous answer, as a Newton loop does.
#include <map>
#include <random>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "cathlab/vessel/builtin.hpp"

namespace {

using namespace cathlab::vessel;

// catheter-node-like points: near the wall of random vessels (0.8 to 1.1 radii off the axis)
struct Workload {
  Tree tree;
  std::vector<Eigen::Vector3d> p, p_moved;
  std::vector<Hint> hints;
};

Workload make(Tree tree, unsigned seed) {
  Workload w{std::move(tree), {}, {}, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 4096; ++i) {
    const int v = std::uniform_int_distribution<int>(0, w.tree.size() - 1)(rng);
    const Centreline& line = w.tree.vessel(v).line;
    const CurvePoint cp = line.eval(line.s_end() * u(rng));
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d p = cp.c + cp.r * (0.8 + 0.3 * u(rng)) * dir;
    w.p.push_back(p);
    // the same node one Newton iteration later: moved by up to 0.2 mm
    w.p_moved.push_back(p + 2e-4 * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized() * u(rng));
    w.hints.push_back(w.tree.query(p, 5e-4).hint());
  }
  return w;
}

void run(benchmark::State& state, const Workload& w, bool warm) {
  size_t i = 0;
  double sink = 0;
  for (auto _ : state) {
    const size_t k = i++ & 4095;
    const WallQuery q = warm ? w.tree.query(w.p_moved[k], 5e-4, &w.hints[k]) : w.tree.query(w.p_moved[k], 5e-4);
    sink += q.value + q.hessian(0, 0);
    benchmark::DoNotOptimize(sink);
  }
  state.counters["vessels"] = w.tree.size();
  state.counters["pieces"] = w.tree.piece_count();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}

const Workload& synthetic(int n) {
  static std::map<int, Workload> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, make(Tree::build(synthetic_tree(n)), 1)).first;
  return it->second;
}

void BM_QueryCold(benchmark::State& s) { run(s, synthetic(static_cast<int>(s.range(0))), false); }
void BM_QueryWarm(benchmark::State& s) { run(s, synthetic(static_cast<int>(s.range(0))), true); }
void BM_ArchCold(benchmark::State& s) {
  static const Workload w = make(build_scene(aortic_arch_scene(ArchType::II)).tree, 2);
  run(s, w, false);
}
void BM_ArchWarm(benchmark::State& s) {
  static const Workload w = make(build_scene(aortic_arch_scene(ArchType::II)).tree, 2);
  run(s, w, true);
}

BENCHMARK(BM_QueryCold)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK(BM_QueryWarm)->Arg(1)->Arg(10)->Arg(100)->Arg(1000);
BENCHMARK(BM_ArchCold);
BENCHMARK(BM_ArchWarm);

}  // namespace
