// catheter_json — catheter files: lengths in mm, angles in degrees, moduli in MPa at the edge,
// SI inside. Every key is checked; unknown keys are errors (a typo must not silently default).
#include "cathlab/navio/catheter_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cathlab/nav/model.hpp"

#ifndef CATHLAB_CATHETER_DIR
#define CATHLAB_CATHETER_DIR ""
#endif

namespace cathlab::navio {

namespace {

using json = nlohmann::json;

struct Reader {
  const std::string& source;
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw nav::Error(source + ": " + field + ": " + what);
  }
  void keys(const json& j, const std::string& at, const std::set<std::string>& allowed) const {
    if (!j.is_object()) fail(at, "must be an object");
    for (auto it = j.begin(); it != j.end(); ++it)
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& a : allowed) list += " " + a;
        fail(at.empty() ? it.key() : at + "." + it.key(), "unknown key (allowed:" + list + ")");
      }
  }
  double num(const json& j, const std::string& at, const std::string& key, bool required, double def = 0.0) const {
    const std::string f = at.empty() ? key : at + "." + key;
    if (!j.contains(key)) {
      if (required) fail(f, "missing");
      return def;
    }
    if (!j[key].is_number()) fail(f, "must be a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) fail(f, "must be finite");
    return v;
  }
  std::string str(const json& j, const std::string& key, bool required) const {
    if (!j.contains(key)) {
      if (required) fail(key, "missing");
      return {};
    }
    if (!j[key].is_string()) fail(key, "must be a string");
    return j[key].get<std::string>();
  }
};

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

nav::CatheterDef parse_catheter_json(std::string_view text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw nav::Error(source + ": JSON syntax: " + e.what());
  }
  const Reader r{source};
  r.keys(j, "", {"name", "description", "length_mm", "head", "zones", "sources", "estimates", "family"});
  nav::CatheterDef c;
  c.name = r.str(j, "name", true);
  c.description = r.str(j, "description", false);
  c.length_m = r.num(j, "", "length_mm", true) * 1e-3;
  if (!(c.length_m > 0)) r.fail("length_mm", "must be > 0");
  for (const char* k : {"sources", "estimates"})
    if (j.contains(k) && !j[k].is_array()) r.fail(k, "must be an array of strings");
  if (j.contains("head")) {
    if (!j["head"].is_array()) r.fail("head", "must be an array");
    for (size_t i = 0; i < j["head"].size(); ++i) {
      const json& p = j["head"][i];
      const std::string at = "head[" + std::to_string(i) + "]";
      if (!p.is_object() || !p.contains("type") || !p["type"].is_string()) r.fail(at + ".type", "missing (straight or arc)");
      const std::string type = p["type"].get<std::string>();
      nav::ShapePiece sp;
      if (type == "straight") {
        r.keys(p, at, {"type", "length_mm", "note"});
        sp.kind = nav::ShapePiece::Kind::straight;
        sp.length_m = r.num(p, at, "length_mm", true) * 1e-3;
        if (!(sp.length_m > 0)) r.fail(at + ".length_mm", "must be > 0");
      } else if (type == "arc") {
        r.keys(p, at, {"type", "radius_mm", "angle_deg", "plane_deg", "note"});
        sp.kind = nav::ShapePiece::Kind::arc;
        sp.radius_m = r.num(p, at, "radius_mm", true) * 1e-3;
        sp.angle_rad = r.num(p, at, "angle_deg", true) * kDeg;
        sp.plane_rad = r.num(p, at, "plane_deg", false, 0.0) * kDeg;
        if (!(sp.radius_m > 0)) r.fail(at + ".radius_mm", "must be > 0");
        if (!(sp.angle_rad > 0)) r.fail(at + ".angle_deg", "must be > 0");
      } else {
        r.fail(at + ".type", "'" + type + "' unknown (straight or arc)");
      }
      c.head.push_back(sp);
    }
  }
  if (!j.contains("zones") || !j["zones"].is_array() || j["zones"].empty())
    r.fail("zones", "missing (an array of material zones, tip first)");
  for (size_t i = 0; i < j["zones"].size(); ++i) {
    const json& z = j["zones"][i];
    const std::string at = "zones[" + std::to_string(i) + "]";
    r.keys(z, at,
           {"name", "length_mm", "outer_diameter_mm", "french", "inner_diameter_mm", "youngs_modulus_mpa", "poisson",
            "density_kg_m3", "wall_friction", "note"});
    nav::MaterialZone mz;
    mz.name = z.contains("name") && z["name"].is_string() ? z["name"].get<std::string>() : "zone" + std::to_string(i);
    const bool last = (i + 1 == j["zones"].size());
    mz.length_m = r.num(z, at, "length_mm", !last, 0.0) * 1e-3;
    if (z.contains("french") == z.contains("outer_diameter_mm")) r.fail(at, "give exactly one of french, outer_diameter_mm");
    // French size: outer diameter = Fr / 3 mm (REFERENCES 1.1)
    mz.section.outer_diameter =
        z.contains("french") ? r.num(z, at, "french", true) / 3.0 * 1e-3 : r.num(z, at, "outer_diameter_mm", true) * 1e-3;
    mz.section.inner_diameter = r.num(z, at, "inner_diameter_mm", false, 0.0) * 1e-3;
    mz.section.youngs_modulus = r.num(z, at, "youngs_modulus_mpa", true) * 1e6;
    const double nu = r.num(z, at, "poisson", false, 0.4);
    if (!(nu > -1.0 && nu < 0.5)) r.fail(at + ".poisson", "must be in (-1, 0.5)");
    mz.section.shear_modulus = mz.section.youngs_modulus / (2.0 * (1.0 + nu));
    mz.section.density = r.num(z, at, "density_kg_m3", false, 1100.0);
    if (z.contains("wall_friction")) {
      mz.wall_friction = r.num(z, at, "wall_friction", true);
      if (!(mz.wall_friction >= 0.0 && mz.wall_friction <= 2.0)) r.fail(at + ".wall_friction", "must be in [0, 2]");
    }
    c.zones.push_back(mz);
  }
  if (const std::string e = nav::validate_catheter(c); !e.empty()) throw nav::Error(source + ": " + e);
  return c;
}

nav::CatheterDef load_catheter_file(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw nav::Error(path.string() + ": cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_catheter_json(ss.str(), path.string());
}

std::vector<std::filesystem::path> catheter_dirs() {
  std::vector<std::filesystem::path> d;
  if (const char* env = std::getenv("CATHLAB_CATHETERS"); env != nullptr && *env) d.emplace_back(env);
  if (*CATHLAB_CATHETER_DIR) d.emplace_back(CATHLAB_CATHETER_DIR);
  return d;
}

std::vector<std::string> catheter_names() {
  std::vector<std::string> n;
  for (const auto& dir : catheter_dirs()) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".json") n.push_back(e.path().stem().string());
  }
  std::sort(n.begin(), n.end());
  n.erase(std::unique(n.begin(), n.end()), n.end());
  return n;
}

nav::CatheterDef load_catheter(std::string_view spec) {
  const std::filesystem::path p{std::string(spec)};
  if (p.extension() == ".json" || p.has_parent_path()) return load_catheter_file(p);
  for (const auto& dir : catheter_dirs())
    if (std::filesystem::exists(dir / (p.string() + ".json"))) return load_catheter_file(dir / (p.string() + ".json"));
  std::string known;
  for (const auto& n : catheter_names()) known += " " + n;
  throw nav::Error("catheter '" + std::string(spec) + "' is not in the library; known:" + known);
}

}  // namespace cathlab::navio
