// problem_io — JSON -> Problem -> (RodModel, RodData), with errors that name the field.
#include "cathlab/rod/problem_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

namespace cathlab::rod {

namespace {

using nlohmann::json;

constexpr double kMm = 1e-3;
constexpr double kDeg = std::numbers::pi / 180.0;

// a field error carries its path
struct FieldError {
  std::string msg;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw FieldError{path + ": " + what}; }

void check_keys(const json& j, const std::string& path, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(path, "must be an object");
  const std::set<std::string> ok(allowed.begin(), allowed.end());
  for (auto it = j.begin(); it != j.end(); ++it)
    if (ok.count(it.key()) == 0) fail(path + "." + it.key(), "unknown key");
}

double number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be finite");
  return v;
}
double positive(const json& j, const std::string& path) {
  const double v = number(j, path);
  if (!(v > 0.0)) fail(path, "must be > 0");
  return v;
}
// a value in a file's unit converted to SI: a number too large for a double once converted is
// named as such (not as "must be > 0" from a later check of the infinite result)
double to_si(double v, double factor, const std::string& path) {
  const double si = v * factor;
  if (!std::isfinite(si)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "too large: %g does not fit a double once converted to SI", v);
    fail(path, buf);
  }
  return si;
}
double non_negative(const json& j, const std::string& path) {
  const double v = number(j, path);
  if (!(v >= 0.0)) fail(path, "must be >= 0");
  return v;
}
int integer(const json& j, const std::string& path) {
  if (!j.is_number_integer()) fail(path, "must be an integer");
  return j.get<int>();
}
Vec3 vec3(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) fail(path, "must be an array of 3 numbers");
  return Vec3(number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]"));
}
const json& required(const json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) fail(path + "." + key, "missing");
  return j.at(key);
}

Section parse_section(const json& j, const std::string& path) {
  check_keys(j, path, {"outer_diameter_mm", "inner_diameter_mm", "youngs_modulus_mpa", "shear_modulus_mpa",
                       "poisson_ratio", "density_kg_m3"});
  Section s;
  s.outer_diameter = positive(required(j, "outer_diameter_mm", path), path + ".outer_diameter_mm") * kMm;
  s.inner_diameter =
      j.contains("inner_diameter_mm") ? non_negative(j["inner_diameter_mm"], path + ".inner_diameter_mm") * kMm : 0.0;
  if (!(s.inner_diameter < s.outer_diameter)) fail(path + ".inner_diameter_mm", "must be < outer_diameter_mm");
  s.youngs_modulus =
      to_si(positive(required(j, "youngs_modulus_mpa", path), path + ".youngs_modulus_mpa"), 1e6, path + ".youngs_modulus_mpa");
  if (j.contains("shear_modulus_mpa") && j.contains("poisson_ratio"))
    fail(path + ".poisson_ratio", "give shear_modulus_mpa or poisson_ratio, not both");
  if (j.contains("shear_modulus_mpa")) {
    s.shear_modulus = to_si(positive(j["shear_modulus_mpa"], path + ".shear_modulus_mpa"), 1e6, path + ".shear_modulus_mpa");
  } else {
    const double nu = j.contains("poisson_ratio") ? number(j["poisson_ratio"], path + ".poisson_ratio") : 0.4;
    if (!(nu > -1.0 && nu < 0.5)) fail(path + ".poisson_ratio", "must be in (-1, 0.5)");
    s.shear_modulus = s.youngs_modulus / (2.0 * (1.0 + nu));
  }
  s.density = j.contains("density_kg_m3") ? non_negative(j["density_kg_m3"], path + ".density_kg_m3") : 0.0;
  return s;
}

void parse(const json& root, Problem& p) {
  check_keys(root, "problem",
             {"description", "variant", "elements", "reference", "sections", "clamp", "loads", "constraints", "solver"});
  if (root.contains("variant")) {
    if (!root["variant"].is_string() || !parse_variant(root["variant"].get<std::string>(), p.variant))
      fail("variant", "must be \"paper\", \"leftlog\" or \"midpoint\"");
  }
  if (root.contains("elements")) {
    p.elements = integer(root["elements"], "elements");
    if (p.elements < 1 || p.elements > kMaxElements) fail("elements", "must be in 1.." + std::to_string(kMaxElements));
  }
  // named sections
  std::vector<std::pair<std::string, Section>> named;
  if (root.contains("sections")) {
    const json& s = root["sections"];
    if (!s.is_object()) fail("sections", "must be an object of named sections");
    for (auto it = s.begin(); it != s.end(); ++it) named.emplace_back(it.key(), parse_section(it.value(), "sections." + it.key()));
  }
  const json& ref = required(root, "reference", "problem");
  check_keys(ref, "reference", {"origin_mm", "tangent", "normal", "segments"});
  if (ref.contains("origin_mm")) p.reference.origin = vec3(ref["origin_mm"], "reference.origin_mm") * kMm;
  if (ref.contains("tangent")) {
    p.reference.tangent = vec3(ref["tangent"], "reference.tangent");
    if (!(p.reference.tangent.norm() > 0.0)) fail("reference.tangent", "must not be zero");
  }
  if (ref.contains("normal")) p.normal = vec3(ref["normal"], "reference.normal");
  const json& segs = required(ref, "segments", "reference");
  if (!segs.is_array() || segs.empty()) fail("reference.segments", "must be a non-empty array");
  for (std::size_t k = 0; k < segs.size(); ++k) {
    const std::string path = "reference.segments[" + std::to_string(k) + "]";
    const json& sj = segs[k];
    if (!sj.is_object()) fail(path, "must be an object");
    Segment seg;
    const json& type = required(sj, "type", path);
    if (!type.is_string()) fail(path + ".type", "must be a string");
    const std::string t = type.get<std::string>();
    if (t == "straight") {
      check_keys(sj, path, {"type", "length_mm", "elements", "section"});
      seg.kind = Segment::Kind::straight;
      seg.length = positive(required(sj, "length_mm", path), path + ".length_mm") * kMm;
    } else if (t == "arc") {
      check_keys(sj, path, {"type", "radius_mm", "angle_deg", "axis", "elements", "section"});
      seg.kind = Segment::Kind::arc;
      seg.radius = positive(required(sj, "radius_mm", path), path + ".radius_mm") * kMm;
      seg.angle = number(required(sj, "angle_deg", path), path + ".angle_deg") * kDeg;
      if (seg.angle == 0.0) fail(path + ".angle_deg", "must be non-zero");
      if (sj.contains("axis")) seg.axis = vec3(sj["axis"], path + ".axis");
    } else if (t == "polyline") {
      check_keys(sj, path, {"type", "points_mm", "elements", "section"});
      seg.kind = Segment::Kind::polyline;
      const json& pts = required(sj, "points_mm", path);
      if (!pts.is_array() || pts.empty()) fail(path + ".points_mm", "must be a non-empty array of [x, y, z]");
      for (std::size_t i = 0; i < pts.size(); ++i)
        seg.points.push_back(vec3(pts[i], path + ".points_mm[" + std::to_string(i) + "]") * kMm);
    } else {
      fail(path + ".type", "must be \"straight\", \"arc\" or \"polyline\"");
    }
    if (sj.contains("elements")) {
      seg.elements = integer(sj["elements"], path + ".elements");
      if (seg.elements < 1 || seg.elements > kMaxElements)
        fail(path + ".elements", "must be in 1.." + std::to_string(kMaxElements));
    }
    const json& sec = required(sj, "section", path);
    if (sec.is_string()) {
      bool found = false;
      for (const auto& [name, s] : named)
        if (name == sec.get<std::string>()) {
          seg.section = s;
          found = true;
        }
      if (!found) fail(path + ".section", "no section named \"" + sec.get<std::string>() + "\" in sections");
    } else {
      seg.section = parse_section(sec, path + ".section");
    }
    p.reference.segments.push_back(seg);
  }
  if (root.contains("clamp")) {
    const json& c = root["clamp"];
    check_keys(c, "clamp", {"position_mm", "rotation_deg"});
    p.clamp_given = true;
    p.clamp_pos = c.contains("position_mm") ? Vec3(vec3(c["position_mm"], "clamp.position_mm") * kMm) : p.reference.origin;
    if (c.contains("rotation_deg")) p.clamp_rotvec = vec3(c["rotation_deg"], "clamp.rotation_deg") * kDeg;
  }
  if (root.contains("loads")) {
    const json& l = root["loads"];
    check_keys(l, "loads", {"gravity_m_s2", "point"});
    if (l.contains("gravity_m_s2")) p.gravity = vec3(l["gravity_m_s2"], "loads.gravity_m_s2");
    if (l.contains("point")) {
      const json& pts = l["point"];
      if (!pts.is_array()) fail("loads.point", "must be an array");
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const std::string path = "loads.point[" + std::to_string(k) + "]";
        check_keys(pts[k], path, {"node", "force_n", "torque_nmm"});
        PointLoadSpec ps;
        ps.node = integer(required(pts[k], "node", path), path + ".node");
        if (pts[k].contains("force_n")) ps.force = vec3(pts[k]["force_n"], path + ".force_n");
        if (pts[k].contains("torque_nmm")) ps.torque = vec3(pts[k]["torque_nmm"], path + ".torque_nmm") * kMm;
        p.loads.push_back(ps);
      }
    }
  }
  if (root.contains("constraints")) {
    const json& cs = root["constraints"];
    if (!cs.is_array()) fail("constraints", "must be an array");
    if (cs.size() > static_cast<std::size_t>(kMaxConstraints)) fail("constraints", "at most 32 rows");
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const std::string path = "constraints[" + std::to_string(k) + "]";
      check_keys(cs[k], path, {"node", "coef", "value_mm"});
      ConstraintSpec c;
      c.node = integer(required(cs[k], "node", path), path + ".node");
      const json& co = required(cs[k], "coef", path);
      if (!co.is_array() || co.size() != 6) fail(path + ".coef", "must be 6 numbers (position part, rotation part)");
      for (int i = 0; i < 6; ++i) c.coef(i) = number(co[i], path + ".coef[" + std::to_string(i) + "]");
      if (!(c.coef.norm() > 0.0)) fail(path + ".coef", "must not be all zero");
      c.value = cs[k].contains("value_mm") ? number(cs[k]["value_mm"], path + ".value_mm") * kMm : 0.0;
      p.constraints.push_back(c);
    }
  }
  if (root.contains("solver")) {
    const json& s = root["solver"];
    check_keys(s, "solver", {"load_steps", "max_iterations", "tolerance", "max_rotation_step_deg"});
    if (s.contains("load_steps")) {
      p.settings.load_steps = integer(s["load_steps"], "solver.load_steps");
      if (p.settings.load_steps < 1) fail("solver.load_steps", "must be >= 1");
    }
    if (s.contains("max_iterations")) {
      p.settings.max_iterations = integer(s["max_iterations"], "solver.max_iterations");
      if (p.settings.max_iterations < 1) fail("solver.max_iterations", "must be >= 1");
    }
    if (s.contains("tolerance")) p.settings.tolerance = positive(s["tolerance"], "solver.tolerance");
    if (s.contains("max_rotation_step_deg"))
      p.settings.max_rotation_step = positive(s["max_rotation_step_deg"], "solver.max_rotation_step_deg") * kDeg;
  }
}

int node_index(int node, int nnode) { return node < 0 ? nnode + node : node; }

}  // namespace

std::string parse_problem(const std::string& text, Problem& out) {
  Problem p;
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (1e999)
    return std::string("json: ") + e.what();
  }
  try {
    parse(root, p);
  } catch (const FieldError& e) {
    return e.msg;
  } catch (const json::exception& e) {
    return std::string("json: ") + e.what();
  }
  out = std::move(p);
  return {};
}

std::string load_problem_file(const std::string& path, Problem& out) {
  std::ifstream f(path);
  if (!f) return path + ": cannot read";
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string err = parse_problem(ss.str(), out);
  return err.empty() ? err : path + ": " + err;
}

std::string instantiate_problem(const Problem& p, RodModel& m, RodData& d) {
  std::vector<Vec3> nodes;
  std::vector<Section> secs;
  std::string err = build_reference(p.reference, p.elements, nodes, secs);
  if (!err.empty()) return "reference." + err;
  err = build_model(m, nodes, secs, p.variant, p.normal);
  if (!err.empty()) return err;
  make_data(m, d);
  const int nn = m.nnode();
  d.gravity = p.gravity;
  for (std::size_t k = 0; k < p.loads.size(); ++k) {
    const int i = node_index(p.loads[k].node, nn);
    if (i < 0 || i >= nn)
      return "loads.point[" + std::to_string(k) + "].node: " + std::to_string(p.loads[k].node) + " outside 0.." +
             std::to_string(nn - 1) + " (or -1..-" + std::to_string(nn) + ")";
    // node 0 is held by the clamp, which takes any load put there: the load would do nothing
    if (i == 0)
      return "loads.point[" + std::to_string(k) + "].node: " + std::to_string(p.loads[k].node) +
             " is the clamped node (a load there goes into the clamp): use a free node 1.." + std::to_string(nn - 1);
    d.force[i] += p.loads[k].force;
    d.torque[i] += p.loads[k].torque;
  }
  for (std::size_t k = 0; k < p.constraints.size(); ++k) {
    const int i = node_index(p.constraints[k].node, nn);
    if (i < 1 || i >= nn)
      return "constraints[" + std::to_string(k) + "].node: must be a free node 1.." + std::to_string(nn - 1);
    LinearConstraint c;
    c.node_a = i;
    c.coef_a = p.constraints[k].coef;
    c.value = p.constraints[k].value;
    d.constraints.push_back(c);
  }
  if (p.clamp_given) {
    d.clamp_pos = p.clamp_pos;
    d.clamp_rot = expmap(p.clamp_rotvec);
  }
  return {};
}

}  // namespace cathlab::rod
