// cathlab rod — solve a static rod problem from JSON and print the equilibrium.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <nlohmann/json.hpp>
#include <string>

#include "cathlab/rod/problem_io.hpp"
#include "cathlab/rod/solver.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

void rod_usage(std::FILE* f) {
  std::fprintf(f,
               "usage: cathlab rod PROBLEM.json [--variant paper|leftlog|midpoint] [--elements N] [--json] [--tip]\n"
               "  solves a static rod problem (schema: docs/rod.md) and prints node positions [mm] and\n"
               "  rotation vectors [deg], energy, iterations, residual and wall time\n");
}

}  // namespace

int rod_main(int argc, char** argv) {
  std::string path, variant_arg;
  int elements = 0;
  bool as_json = false, tip_only = false;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      rod_usage(stdout);
      return 0;
    } else if (a == "--variant" && i + 1 < argc) {
      variant_arg = argv[++i];
    } else if (a == "--elements" && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || n < 1 || n > rod::kMaxElements) {
        std::fprintf(stderr, "rod: --elements must be an integer in 1..%d\n", rod::kMaxElements);
        return 2;
      }
      elements = static_cast<int>(n);
    } else if (a == "--json") {
      as_json = true;
    } else if (a == "--tip") {
      tip_only = true;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "rod: unknown option '%s'\n", a.c_str());
      rod_usage(stderr);
      return 2;
    } else if (path.empty()) {
      path = a;
    } else {
      std::fprintf(stderr, "rod: more than one problem file\n");
      return 2;
    }
  }
  if (path.empty()) {
    rod_usage(stderr);
    return 2;
  }
  rod::Problem prob;
  std::string err = rod::load_problem_file(path, prob);
  if (!err.empty()) {
    std::fprintf(stderr, "rod: %s\n", err.c_str());
    return 1;
  }
  if (!variant_arg.empty() && !rod::parse_variant(variant_arg, prob.variant)) {
    std::fprintf(stderr, "rod: --variant must be paper, leftlog or midpoint\n");
    return 2;
  }
  if (elements > 0) prob.elements = elements;
  rod::RodModel m;
  rod::RodData d;
  err = rod::instantiate_problem(prob, m, d);
  if (!err.empty()) {
    std::fprintf(stderr, "rod: %s: %s\n", path.c_str(), err.c_str());
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const rod::Status st = rod::solve(m, d, prob.settings);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (st.error != nullptr) {
    std::fprintf(stderr, "rod: %s: %s\n", path.c_str(), st.error);
    return 1;
  }
  const int first = tip_only ? m.nnode() - 1 : 0;
  if (as_json) {
    nlohmann::ordered_json j;
    j["variant"] = rod::variant_name(m.variant);
    j["elements"] = m.nelem();
    j["converged"] = st.converged;
    j["iterations"] = st.iterations;
    j["residual"] = st.residual;
    j["load_factor"] = st.load_factor;
    j["energy_j"] = st.energy;
    j["elastic_energy_j"] = st.elastic_energy;
    j["wall_time_ms"] = ms;
    auto nodes = nlohmann::ordered_json::array();
    for (int i = first; i < m.nnode(); ++i) {
      const rod::Vec3 p = d.pos[i] * 1e3, r = rod::logmap(d.rot[i]) * kDegPerRad, s = d.spin[i] * kDegPerRad;
      nodes.push_back({{"node", i},
                       {"position_mm", {p.x(), p.y(), p.z()}},
                       {"rotation_deg", {r.x(), r.y(), r.z()}},
                       {"applied_rotation_deg", {s.x(), s.y(), s.z()}}});
    }
    j["nodes"] = nodes;
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("variant %s  elements %d  converged %s  iterations %d  residual %.3e  load_factor %.4f\n",
                rod::variant_name(m.variant), m.nelem(), st.converged ? "yes" : "NO", st.iterations, st.residual,
                st.load_factor);
    std::printf("energy %.9e J  elastic %.9e J  wall %.3f ms\n", st.energy, st.elastic_energy, ms);
    std::printf("%6s %14s %14s %14s %12s %12s %12s\n", "node", "x_mm", "y_mm", "z_mm", "rx_deg", "ry_deg", "rz_deg");
    for (int i = first; i < m.nnode(); ++i) {
      const rod::Vec3 p = d.pos[i] * 1e3, r = rod::logmap(d.rot[i]) * kDegPerRad;
      std::printf("%6d %14.6f %14.6f %14.6f %12.6f %12.6f %12.6f\n", i, p.x(), p.y(), p.z(), r.x(), r.y(), r.z());
    }
  }
  if (!st.converged) {
    // stdout has the last iterate; say on stderr why it is not an equilibrium
    std::fprintf(stderr,
                 "rod: %s: not converged after %d iterations (residual %.3e, load factor %.4f of the full load): "
                 "the last iterate is printed, it is not an equilibrium; try more elements, smaller load steps "
                 "(solver.load_steps) or check the section's stiffness\n",
                 path.c_str(), st.iterations, st.residual, st.load_factor);
    return 3;
  }
  return 0;
}

}  // namespace cathlab::app
