// bench_states — the navigation states bench_nav and nav_icount measure, built once here so the
// Google Benchmark figures and the instruction counts are of the same state.
//   arch: 5 F Cobra C2 from the femoral access of builtin aortic_arch_I, pushed in 5 mm steps to
//         the given depth (80 mm: head in the iliac/aorta; 150 mm: further up).
//   full1m: a 5 F catheter with 1 mm elements over its whole 1.2 m, 1 m inserted in a straight
//           1.3 m tube (1000 active elements).
#pragma once

#include <memory>

#include "cathlab/nav/engine.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "cathlab/vessel/builtin.hpp"

namespace cathlab::bench {

inline std::unique_ptr<nav::Engine> make_arch_engine(double inserted_m, const nav::Settings& settings = {}) {
  auto sc = std::make_shared<const vessel::Scene>(vessel::build_scene(vessel::aortic_arch_scene(vessel::ArchType::I)));
  auto eng = std::make_unique<nav::Engine>(sc, navio::load_catheter("cobra_c2"), settings);
  eng->reset(0.02, 0.0);
  while (eng->inserted_m() < inserted_m - 1e-9 && eng->step(5e-3, 0.0).ok) {
  }
  return eng;
}

inline std::unique_ptr<nav::Engine> make_full1m_engine(const nav::Settings& base = {}) {
  auto sc = std::make_shared<const vessel::Scene>(vessel::build_scene(vessel::straight_tube_scene(1.3, 0.004)));
  const nav::CatheterDef c = nav::straight_5f("straight_1mm", 1.2);
  nav::Settings st = base;
  st.head_element_m = 1e-3;
  st.shaft_element_m = 1e-3;
  st.head_region_m = 1.2;
  auto eng = std::make_unique<nav::Engine>(sc, c, st);
  eng->reset(1.0, 0.0);
  return eng;
}

}  // namespace cathlab::bench
