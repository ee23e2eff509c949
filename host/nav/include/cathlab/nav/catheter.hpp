// catheter — what a catheter is made of: a straight shaft, a preformed head at the distal end
// (straight pieces and circular arcs, each bending in its own plane) and material zones along
// the length (a soft tip, a stiffer shaft). Plain data; make_model() discretises it.
//
// Material coordinate u runs from the hub (u = 0) to the tip (u = length_m). The head shape is
// listed from where it leaves the shaft to the tip; material zones are listed from the tip
// back towards the hub, the last one covering whatever remains.
#pragma once

#include <string>
#include <vector>

#include "cathlab/rod/model.hpp"

namespace cathlab::nav {

struct ShapePiece {
  enum class Kind { straight, arc };
  Kind kind = Kind::straight;
  double length_m = 0.0;   // straight: its length [m]
  double radius_m = 0.0;   // arc: bend radius [m]
  double angle_rad = 0.0;  // arc: turning angle [rad] (> 0)
  double plane_rad = 0.0;  // arc: bend direction about the tangent, relative to the previous
                           // arc's bend direction (parallel-transported) [rad]
  double length() const { return kind == Kind::straight ? length_m : radius_m * angle_rad; }
};

struct MaterialZone {
  std::string name;
  double length_m = 0.0;  // [m] along the catheter; 0 on the last zone: the rest
  rod::Section section;
  double wall_friction = -1.0;  // [-] this zone's catheter-wall Coulomb coefficient (its surface:
                                // a hydrophilic coat, bare polymer); < 0: Settings::wall_friction
};

struct CatheterDef {
  std::string name;
  std::string description;
  double length_m = 1.0;                // [m] hub to tip
  std::vector<ShapePiece> head;         // preformed distal shape, shaft end -> tip
  std::vector<MaterialZone> zones;      // tip -> hub
  double head_length() const;           // [m] sum of the head pieces
};

// "" if the definition is usable, else a message naming the field
std::string validate_catheter(const CatheterDef& def);

// reference centreline point and unit tangent at material coordinate u, in the catheter's
// own frame: shaft along +x from the origin, the first arc bending towards +y (plane 0)
struct CurvePose {
  rod::Vec3 p;
  rod::Vec3 t;
};
CurvePose reference_point(const CatheterDef& def, double u_m);

// the section at material coordinate u, and its zone
const rod::Section& section_at(const CatheterDef& def, double u_m);
const MaterialZone& zone_at(const CatheterDef& def, double u_m);

// a straight (no preformed head) catheter of one 5 F polymer section: OD 5/3 mm (REFERENCES 1.1,
// Fr/3), ID 0.965 mm (0.038"), E = 500 MPa (1.3), G = E / 2.8 (nu = 0.4); the benchmarks' rod
CatheterDef straight_5f(const std::string& name, double length_m);

}  // namespace cathlab::nav
