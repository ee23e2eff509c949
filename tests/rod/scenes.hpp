// scenes shared by the rod tests (and mirrored by the benchmarks): straight cantilevers with
// given EI, curved references, and helpers to read the accuracy CSVs.
#pragma once

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cathlab/rod/model.hpp"

namespace cathlab::rod::test {

// solid section with EI = ei and EA / (EI / L^2) = slenderness (L = length), GJ = EI / 1.3
inline Section section_for(double ei, double length, double slenderness = 4e6) {
  // EA L^2 / EI = 16 L^2 / d^2  ->  d = 4 L / sqrt(slenderness)
  Section s;
  s.outer_diameter = 4.0 * length / std::sqrt(slenderness);
  s.inner_diameter = 0.0;
  const double d = s.outer_diameter;
  const double inertia = std::numbers::pi * d * d * d * d / 64.0;
  s.youngs_modulus = ei / inertia;
  s.shear_modulus = s.youngs_modulus / 2.6;  // nu = 0.3
  s.density = 0.0;
  return s;
}

// straight rod of n elements along +x from the origin
inline RodModel straight_rod(int n, Variant v, double length = 1.0, double ei = 1.0, double slenderness = 4e6) {
  std::vector<Vec3> q(n + 1);
  for (int i = 0; i <= n; ++i) q[i] = Vec3(length * i / n, 0.0, 0.0);
  std::vector<Section> s(n, section_for(ei, length, slenderness));
  RodModel m;
  build_model(m, q, s, v);
  return m;
}

// a CSV of numbers with one comment line and one header line, from tests/data/accuracy;
// a missing file throws (naming it) rather than leaving a test with no rows to compare
inline std::vector<std::vector<double>> read_csv(const std::string& name) {
  const std::string path = std::string(CATHLAB_REFERENCE_DIR) + "/accuracy/" + name;
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read the reference table");
  std::vector<std::vector<double>> rows;
  std::string line;
  int k = 0;
  while (std::getline(f, line)) {
    if (k++ < 2) continue;
    std::vector<double> r;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      try {
        r.push_back(std::stod(cell));
      } catch (...) {
        r.push_back(std::nan(""));
      }
    }
    if (!r.empty()) rows.push_back(r);
  }
  return rows;
}

}  // namespace cathlab::rod::test
