#include "cathlab/session/catheters.hpp"

#include <numbers>
#include <stdexcept>

namespace cathlab::session {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// 5 F hollow polymer shaft (REFERENCES 1.1 OD = Fr/3 mm; 0.038" lumen; E mid-range of 1.3)
rod::Section five_french() {
  rod::Section s;
  s.outer_diameter = 1.667e-3;
  s.inner_diameter = 0.965e-3;
  s.youngs_modulus = 500e6;
  s.shear_modulus = 500e6 / 2.8;
  return s;
}

// the soft distal tip: same section, a fifth of the modulus (estimate)
rod::Section soft_tip() {
  rod::Section s = five_french();
  s.youngs_modulus = 100e6;
  s.shear_modulus = 100e6 / 2.8;
  return s;
}

nav::ShapePiece arc(double radius_m, double angle_deg, double plane_rad = 0.0) {
  nav::ShapePiece p;
  p.kind = nav::ShapePiece::Kind::arc;
  p.radius_m = radius_m;
  p.angle_rad = angle_deg * kDeg;
  p.plane_rad = plane_rad;
  return p;
}

nav::ShapePiece straight(double length_m) {
  nav::ShapePiece p;
  p.length_m = length_m;
  return p;
}

}  // namespace

std::vector<std::string> catheter_names() { return {"straight", "angled", "cobra"}; }

nav::CatheterDef builtin_catheter(std::string_view name, double length_m) {
  nav::CatheterDef c;
  c.name = std::string(name);
  c.length_m = length_m;
  if (name == "straight") {
    c.description = "5 F straight shaft";
  } else if (name == "angled") {
    // a 40 degree bend of radius 12 mm and 8 mm straight to the tip (vertebral-like; estimate)
    c.description = "5 F angled tip (vertebral-like, estimated head)";
    c.head = {arc(12e-3, 40.0), straight(8e-3)};
  } else if (name == "cobra") {
    // secondary curve 60 degrees r 20 mm, 15 mm straight, primary 45 degrees r 8 mm back the other
    // way (a C2-like hockey-stick-and-hook; estimate)
    c.description = "5 F Cobra-like two-curve head (estimated head)";
    c.head = {arc(20e-3, 60.0), straight(15e-3), arc(8e-3, 45.0, std::numbers::pi), straight(4e-3)};
  } else {
    std::string known;
    for (const auto& n : catheter_names()) known += " " + n;
    throw std::invalid_argument("catheter '" + std::string(name) + "' is unknown; known:" + known);
  }
  c.zones.push_back({"soft_tip", 0.01, soft_tip()});
  c.zones.push_back({"shaft", 0.0, five_french()});
  return c;
}

}  // namespace cathlab::session
