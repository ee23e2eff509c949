// problem_io — static rod problems from JSON (library cathlab_rodio; the physics library has
// no file I/O). Units are in the field names at this edge: *_mm, *_deg, *_mpa, *_n, *_nmm,
// *_kg_m3, *_m_s2; everything is converted to SI here. Schema: docs/rod.md.
#pragma once

#include <string>
#include <vector>

#include "cathlab/rod/data.hpp"
#include "cathlab/rod/reference.hpp"
#include "cathlab/rod/solver.hpp"

namespace cathlab::rod {

struct PointLoadSpec {
  int node = -1;  // negative: counted from the tip (-1 = tip)
  Vec3 force = Vec3::Zero();   // [N]
  Vec3 torque = Vec3::Zero();  // [N m]
};

struct ConstraintSpec {
  int node = -1;  // as PointLoadSpec::node
  Vec6 coef = Vec6::Zero();
  double value = 0.0;  // [m] (position rows)
};

struct Problem {
  Variant variant = Variant::midpoint;
  int elements = 0;  // 0: per segment
  ReferenceSpec reference;
  Vec3 normal = Vec3(0, 1, 0);  // first element's y axis hint
  bool clamp_given = false;
  Vec3 clamp_pos = Vec3::Zero();   // [m]
  Vec3 clamp_rotvec = Vec3::Zero();  // [rad]
  Vec3 gravity = Vec3::Zero();     // [m/s^2]
  std::vector<PointLoadSpec> loads;
  std::vector<ConstraintSpec> constraints;
  SolverSettings settings;
};

// parses a problem; "" on success, else "<field path>: <what is wrong>"
std::string parse_problem(const std::string& json_text, Problem& out);

// reads and parses a file ("<path>: cannot read" if missing)
std::string load_problem_file(const std::string& path, Problem& out);

// builds model and data (loads, clamp, constraints) for a parsed problem; "" or an error
std::string instantiate_problem(const Problem& p, RodModel& m, RodData& d);

}  // namespace cathlab::rod
