// fixtures — catheters and scenes shared by the nav tests (and the nav tools).
#pragma once

#include <memory>
#include <numbers>

#include "cathlab/nav/catheter.hpp"
#include "cathlab/nav/model.hpp"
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

// the paper's Y-tube pigtail (Sec. 5): catheter 10 units = 100 mm; the paper gives no head
// dimensions, so ours: a 40 degree bend of radius 20 mm (the head leans on the tube wall, as in
// the paper's Fig. 4), 5 mm straight, then a 300 degree curl of radius 3.5 mm
inline CatheterDef ytube_pigtail() {
  CatheterDef c;
  c.name = "pigtail_ytube";
  c.length_m = 0.1;
  ShapePiece bend;
  bend.kind = ShapePiece::Kind::arc;
  bend.radius_m = 20e-3;
  bend.angle_rad = 40.0 * std::numbers::pi / 180.0;
  c.head.push_back(bend);
  ShapePiece st;
  st.length_m = 5e-3;
  c.head.push_back(st);
  ShapePiece curl;
  curl.kind = ShapePiece::Kind::arc;
  curl.radius_m = 3.5e-3;
  curl.angle_rad = 300.0 * std::numbers::pi / 180.0;
  c.head.push_back(curl);
  c.zones.push_back({"shaft", 0.0, five_french()});
  return c;
}

// the straight 5 F catheter with an angled (hockey-stick) head: an arc, then a straight tip
inline CatheterDef angled_head(double length_m, const char* name, double bend_radius_m, double bend_deg,
                               double straight_m) {
  CatheterDef c = straight_catheter(length_m);
  c.name = name;
  ShapePiece bend;
  bend.kind = ShapePiece::Kind::arc;
  bend.radius_m = bend_radius_m;
  bend.angle_rad = bend_deg * std::numbers::pi / 180.0;
  c.head.push_back(bend);
  ShapePiece st;
  st.length_m = straight_m;
  c.head.push_back(st);
  return c;
}

// for the arch: 30 deg bend of radius 25 mm, 10 mm straight (the Y-tube pigtail's 3.5 mm curl
// does not start in the femoral sheath: reset fails there)
inline CatheterDef arch_angled(double length_m) { return angled_head(length_m, "angled_arch", 25e-3, 30.0, 10e-3); }

// the Y-tube runs' discretisation: 1 mm over a 60 mm head, 2 mm shaft
inline Settings ytube_settings() {
  Settings s;
  s.wall_alpha = 1e8;
  s.head_region_m = 0.06;
  s.head_element_m = 1e-3;
  s.shaft_element_m = 2e-3;
  return s;
}

inline std::shared_ptr<const vessel::Scene> scene(const vessel::SceneDef& def) {
  return std::make_shared<const vessel::Scene>(vessel::build_scene(def));
}

}  // namespace cathlab::nav::testing
