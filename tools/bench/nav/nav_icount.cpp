// nav_icount — load-independent figures for one navigation step: sets up the bench_nav states
// (arch80, arch150, full1m) and runs N alternating +0.5 / -0.5 mm steps (--push: N pushes of
// +0.5 mm) in run_steps(), which
// callgrind can count alone:
//   valgrind --tool=callgrind --toggle-collect='*run_steps*' build/bench/nav_icount arch80 50
// Prints per-step means of Newton iterations, substeps, halvings and the last tip position (so
// two builds can be compared for the same answer).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "bench_states.hpp"

namespace {

using namespace cathlab;

struct Totals {
  long iterations = 0, substeps = 0, halvings = 0, not_ok = 0;
  double worst_s = 0.0;
};

// kept out of line so callgrind can count just this
__attribute__((noinline)) void run_steps(nav::Engine& eng, int n, Totals& t, bool alternate) {
  double sign = 1.0;
  for (int k = 0; k < n; ++k) {
    const nav::StepReport& r = eng.step(sign * 0.5e-3, 0.0);
    if (alternate) sign = -sign;
    t.iterations += r.newton_iterations;
    t.substeps += r.substeps;
    t.halvings += r.halvings;
    t.not_ok += r.ok ? 0 : 1;
    if (r.solve_time_s > t.worst_s) t.worst_s = r.solve_time_s;
  }
}

std::unique_ptr<nav::Engine> make(const std::string& which, const nav::Settings& base) {
  if (which == "full1m") return bench::make_full1m_engine(base);
  return bench::make_arch_engine(which == "arch150" ? 0.15 : 0.08, base);
}

// FNV-1a over the bytes of the final state and report (--digest): two builds that print the same
// digest reached bit-identical states, not only the same tip to the printed digit
struct Digest {
  uint64_t h = 1469598103934665603ull;
  void add(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  void add(double x) { add(&x, sizeof x); }
};

uint64_t digest(const nav::Engine& eng) {
  Digest d;
  for (const auto& p : eng.positions()) d.add(p.data(), 3 * sizeof(double));
  for (const auto& r : eng.rotations()) d.add(r.data(), 9 * sizeof(double));
  for (const auto& f : eng.wall_force()) d.add(f.data(), 3 * sizeof(double));
  const nav::StepReport& r = eng.report();
  d.add(r.max_penetration_m);
  d.add(r.max_wall_force_n);
  d.add(r.total_wall_force_n);
  d.add(r.residual);
  d.add(static_cast<double>(r.contact_nodes));
  d.add(static_cast<double>(r.tip_vessel));
  return d.h;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: nav_icount arch80|arch150|full1m STEPS [--tangential|--predictor] [--plain N] [--no-rigid] [--push] [--digest]\n");
    return 2;
  }
  const std::string which = argv[1];
  const int n = std::atoi(argv[2]);
  if ((which != "arch80" && which != "arch150" && which != "full1m") || n < 1) {
    std::fprintf(stderr, "nav_icount: bad scene or step count\n");
    return 2;
  }
  nav::Settings base;
  bool alternate = true, show_digest = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--tangential") base.placement = nav::Placement::tangential;
    else if (a == "--predictor") base.placement = nav::Placement::predictor;
    else if (a == "--plain" && i + 1 < argc) base.plain_newton_iterations = std::atoi(argv[++i]);
    else if (a == "--no-rigid") base.rigid_when_free = false;
    else if (a == "--push") alternate = false;
    else if (a == "--digest") show_digest = true;
    else {
      std::fprintf(stderr, "nav_icount: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  auto eng = make(which, base);
  Totals t;
  run_steps(*eng, n, t, alternate);
  const nav::StepReport& r = eng->report();
  std::printf("%s steps %d  newton/step %.2f  substeps/step %.2f  halvings %ld  not_ok %ld  nodes %d  "
              "worst %.2f ms  tip %.6f %.6f %.6f mm\n",
              which.c_str(), n, double(t.iterations) / n, double(t.substeps) / n, t.halvings, t.not_ok,
              eng->node_count() - eng->first_node(), t.worst_s * 1e3, r.tip_W.x() * 1e3, r.tip_W.y() * 1e3,
              r.tip_W.z() * 1e3);
  if (show_digest) std::printf("digest %016llx\n", static_cast<unsigned long long>(digest(*eng)));
  return 0;
}
