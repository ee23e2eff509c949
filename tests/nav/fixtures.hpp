// fixtures — catheters and scenes shared by the nav tests (and the nav tools).
#pragma once

#include <memory>
#include <numbers>

#include "cathlab/nav/catheter.hpp"
#include "cathlab/vessel/builtin.hpp"
#include "cathlab/vessel/scene.hpp"

namespace cathlab::nav::testing {

// 5 F hollow polymer shaft: OD 1.667 mm (REFERENCES 1.1, Fr/3), ID 0.965 mm (0.038"),
// E = 500 MPa (middle of the derived range, REFERENCES 1.3), nu = 0.4
inline rod::Section five_french(double e_pa = 500e6) {
  rod::Section s;
  s.outer_diameter = 1.667e-3;
  s.inner_diameter = 0.965e-3;
  s.youngs_modulus = e_pa;
  s.shear_modulus = e_pa / 2.8;
  return s;
}

inline CatheterDef straight_catheter(double length_m) {
  CatheterDef c;
  c.name = "straight_test";
  c.length_m = length_m;
  c.zones.push_back({"shaft", 0.0, five_french()});
  return c;
}

// the paper's Y-tube pigtail (Sec. 5): catheter 10 units = 100 mm, a loop of radius 0.4 unit
// (the curl fits the 1-unit tube beside the shaft)
inline CatheterDef ytube_pigtail() {
  CatheterDef c;
  c.name = "pigtail_ytube";
  c.length_m = 0.1;
  ShapePiece arc;
  arc.kind = ShapePiece::Kind::arc;
  arc.radius_m = 4e-3;
  arc.angle_rad = 1.75 * std::numbers::pi;
  c.head.push_back(arc);
  c.zones.push_back({"shaft", 0.0, five_french()});
  return c;
}

inline std::shared_ptr<const vessel::Scene> scene(const vessel::SceneDef& def) {
  return std::make_shared<const vessel::Scene>(vessel::build_scene(def));
}

}  // namespace cathlab::nav::testing
