// scene_json — scene files: JSON with mm / degree fields, checked field by field so an error
// names its path (vessels[2].radii_mm[4]); unknown fields are errors too (they are typos).
#include "cathlab/vesselio/scene_json.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cathlab/vessel/builtin.hpp"
#include "cathlab/vessel/error.hpp"
#include "cathlab/vesselio/import.hpp"
#include "cathlab/vesselio/vtp.hpp"

namespace cathlab::vesselio {

namespace {

using nlohmann::json;
using vessel::Error;
constexpr double kMm = 1e-3;

struct Reader {
  std::string source;
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw Error(source + ": " + path + ": " + msg);
  }
  void only(const json& j, const std::string& path, std::initializer_list<const char*> keys) const {
    if (!j.is_object()) fail(path, "expected an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known |= it.key() == k;
      if (!known) {
        std::string list;
        for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
        fail(path.empty() ? it.key() : path + "." + it.key(), "unknown field (expected one of: " + list + ")");
      }
    }
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "not finite");
    return v;
  }
  double positive(const json& j, const std::string& path) const {
    const double v = number(j, path);
    if (!(v > 0)) fail(path, "must be > 0");
    return v;
  }
  int integer(const json& j, const std::string& path) const {
    if (!j.is_number_integer()) fail(path, "expected an integer");
    return j.get<int>();
  }
  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string");
    return j.get<std::string>();
  }
  Eigen::Vector3d vec3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "expected [x, y, z]");
    return {number(j[0], path + "[0]"), number(j[1], path + "[1]"), number(j[2], path + "[2]")};
  }
  const json& required(const json& j, const std::string& path, const char* key) const {
    if (!j.contains(key)) fail(path.empty() ? key : path + "." + key, "required field missing");
    return j.at(key);
  }
};

double unit_metres(const Reader& rd, const json& j, const std::string& path) {
  const std::string u = rd.string(j, path);
  if (u == "m") return 1.0;
  if (u == "cm") return 0.01;
  if (u == "mm") return 0.001;
  rd.fail(path, "unit '" + u + "' unknown (m, cm or mm)");
}

}  // namespace

vessel::SceneDef parse_scene_json(std::string_view text, const std::filesystem::path& base_dir, const std::string& source) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // turn the byte offset into line:column
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') ++line, col = 1;
      else ++col;
    }
    throw Error(source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": JSON syntax error: " + e.what());
  } catch (const json::exception& e) {
    // out_of_range: a number beyond double (1e999) — nlohmann gives no position for it
    throw Error(source + ": JSON number out of range: " + e.what());
  }
  const Reader rd{source};
  rd.only(root, "", {"format", "version", "name", "description", "radius_policy", "vessels", "access",
                     "catheter_length_mm", "c_arm", "display"});
  if (rd.string(rd.required(root, "", "format"), "format") != "cathlab-scene")
    rd.fail("format", "expected \"cathlab-scene\"");
  if (rd.integer(rd.required(root, "", "version"), "version") != 1) rd.fail("version", "only version 1 is known");

  vessel::SceneDef sc;
  sc.name = rd.string(rd.required(root, "", "name"), "name");
  if (root.contains("description")) sc.description = rd.string(root["description"], "description");
  if (root.contains("radius_policy")) {
    const std::string p = rd.string(root["radius_policy"], "radius_policy");
    if (p == "reject") sc.tree.radius_policy = vessel::RadiusPolicy::reject;
    else if (p == "clamp") sc.tree.radius_policy = vessel::RadiusPolicy::clamp;
    else rd.fail("radius_policy", "expected \"reject\" or \"clamp\"");
  }

  const json& vs = rd.required(root, "", "vessels");
  if (!vs.is_array() || vs.empty()) rd.fail("vessels", "expected a non-empty array");
  for (size_t i = 0; i < vs.size(); ++i) {
    const std::string at = "vessels[" + std::to_string(i) + "]";
    const json& jv = vs[i];
    rd.only(jv, at, {"name", "parent", "flow", "points_mm", "radii_mm", "tangent_start", "tangent_end", "import"});
    const std::string name = rd.string(rd.required(jv, at, "name"), at + ".name");
    std::string parent;
    if (jv.contains("parent")) parent = rd.string(jv["parent"], at + ".parent");
    vessel::Flow flow = vessel::Flow::along_s;
    if (jv.contains("flow")) {
      const std::string f = rd.string(jv["flow"], at + ".flow");
      if (f == "along_s") flow = vessel::Flow::along_s;
      else if (f == "against_s") flow = vessel::Flow::against_s;
      else rd.fail(at + ".flow", "expected \"along_s\" or \"against_s\"");
    }
    if (jv.contains("import")) {
      if (jv.contains("points_mm") || jv.contains("radii_mm"))
        rd.fail(at, "give either import or points_mm/radii_mm, not both");
      const std::string ip = at + ".import";
      const json& ji = jv["import"];
      rd.only(ji, ip, {"file", "units", "radius_array", "cells", "resample_mm"});
      ImportOptions opt;
      opt.name = name;
      opt.parent = parent;
      if (!ji.contains("units")) rd.fail(ip + ".units", "required: declare the file's length unit (VMR files are in cm)");
      opt.unit_m = unit_metres(rd, ji["units"], ip + ".units");
      std::string radius_array = "MaximumInscribedSphereRadius";
      if (ji.contains("radius_array")) radius_array = rd.string(ji["radius_array"], ip + ".radius_array");
      if (ji.contains("cells")) {
        if (!ji["cells"].is_array()) rd.fail(ip + ".cells", "expected an array of cell indices");
        for (size_t k = 0; k < ji["cells"].size(); ++k)
          opt.cells.push_back(rd.integer(ji["cells"][k], ip + ".cells[" + std::to_string(k) + "]"));
      }
      if (ji.contains("resample_mm")) opt.resample_m = rd.positive(ji["resample_mm"], ip + ".resample_mm") * kMm;
      std::filesystem::path file = rd.string(rd.required(ji, ip, "file"), ip + ".file");
      if (file.is_relative()) file = base_dir / file;
      VtpCentrelines c;
      try {
        c = read_vtp(file, radius_array);
      } catch (const Error& e) {
        rd.fail(ip + ".file", e.what());
      }
      for (vessel::VesselDef& v : to_vessels(c, opt, source + ": " + ip)) {
        v.flow = flow;
        sc.tree.vessels.push_back(std::move(v));
      }
      continue;
    }
    vessel::VesselDef v;
    v.name = name;
    v.parent = parent;
    v.flow = flow;
    const json& jp = rd.required(jv, at, "points_mm");
    const json& jr = rd.required(jv, at, "radii_mm");
    if (!jp.is_array()) rd.fail(at + ".points_mm", "expected an array of [x, y, z]");
    if (!jr.is_array()) rd.fail(at + ".radii_mm", "expected an array of numbers");
    if (jp.size() != jr.size())
      rd.fail(at + ".radii_mm", std::to_string(jr.size()) + " radii for " + std::to_string(jp.size()) + " points");
    for (size_t k = 0; k < jp.size(); ++k) {
      v.points_m.push_back(rd.vec3(jp[k], at + ".points_mm[" + std::to_string(k) + "]") * kMm);
      v.radii_m.push_back(rd.positive(jr[k], at + ".radii_mm[" + std::to_string(k) + "]") * kMm);
    }
    if (jv.contains("tangent_start")) v.tangent_start = rd.vec3(jv["tangent_start"], at + ".tangent_start");
    if (jv.contains("tangent_end")) v.tangent_end = rd.vec3(jv["tangent_end"], at + ".tangent_end");
    sc.tree.vessels.push_back(std::move(v));
  }

  const json& ja = rd.required(root, "", "access");
  rd.only(ja, "access", {"position_mm", "direction"});
  sc.access_p_W = rd.vec3(rd.required(ja, "access", "position_mm"), "access.position_mm") * kMm;
  sc.access_dir_W = rd.vec3(rd.required(ja, "access", "direction"), "access.direction");
  if (root.contains("catheter_length_mm"))
    sc.catheter_length_m = rd.positive(root["catheter_length_mm"], "catheter_length_mm") * kMm;
  if (root.contains("c_arm")) {
    const json& jc = root["c_arm"];
    rd.only(jc, "c_arm", {"lao_deg", "cranial_deg", "sid_mm", "sod_mm", "detector_mm", "isocentre_mm"});
    if (jc.contains("lao_deg")) sc.c_arm.lao_deg = rd.number(jc["lao_deg"], "c_arm.lao_deg");
    if (jc.contains("cranial_deg")) sc.c_arm.cranial_deg = rd.number(jc["cranial_deg"], "c_arm.cranial_deg");
    if (jc.contains("sid_mm")) sc.c_arm.sid_m = rd.positive(jc["sid_mm"], "c_arm.sid_mm") * kMm;
    if (jc.contains("sod_mm")) sc.c_arm.sod_m = rd.positive(jc["sod_mm"], "c_arm.sod_mm") * kMm;
    if (jc.contains("detector_mm")) sc.c_arm.detector_m = rd.positive(jc["detector_mm"], "c_arm.detector_mm") * kMm;
    if (jc.contains("isocentre_mm")) sc.c_arm.isocentre_W = rd.vec3(jc["isocentre_mm"], "c_arm.isocentre_mm") * kMm;
  }
  if (root.contains("display")) {
    const json& jd = root["display"];
    rd.only(jd, "display", {"width_px", "height_px", "frame_rate_hz"});
    if (jd.contains("width_px")) sc.display.width_px = rd.integer(jd["width_px"], "display.width_px");
    if (jd.contains("height_px")) sc.display.height_px = rd.integer(jd["height_px"], "display.height_px");
    if (jd.contains("frame_rate_hz")) sc.display.frame_rate_hz = rd.positive(jd["frame_rate_hz"], "display.frame_rate_hz");
  }
  return sc;
}

vessel::SceneDef load_scene_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_scene_json(ss.str(), path.parent_path(), path.string());
}

vessel::SceneDef load_scene(std::string_view spec) {
  if (spec.starts_with("builtin:")) return vessel::builtin_scene_def(spec.substr(8));
  return load_scene_file(std::filesystem::path(spec));
}

std::string scene_to_json(const vessel::SceneDef& d) {
  nlohmann::ordered_json j;
  auto mm3 = [](const Eigen::Vector3d& p) {
    // 1e-6 mm resolution keeps round trips exact to far below any tolerance
    auto r = [](double v) { return std::round(v * 1e9) / 1e6; };
    return nlohmann::ordered_json::array({r(p.x()), r(p.y()), r(p.z())});
  };
  auto dir3 = [](const Eigen::Vector3d& p) { return nlohmann::ordered_json::array({p.x(), p.y(), p.z()}); };
  j["format"] = "cathlab-scene";
  j["version"] = 1;
  j["name"] = d.name;
  if (!d.description.empty()) j["description"] = d.description;
  if (d.tree.radius_policy == vessel::RadiusPolicy::clamp) j["radius_policy"] = "clamp";
  j["vessels"] = nlohmann::ordered_json::array();
  for (const vessel::VesselDef& v : d.tree.vessels) {
    nlohmann::ordered_json jv;
    jv["name"] = v.name;
    if (!v.parent.empty()) jv["parent"] = v.parent;
    if (v.flow == vessel::Flow::against_s) jv["flow"] = "against_s";
    jv["points_mm"] = nlohmann::ordered_json::array();
    for (const auto& p : v.points_m) jv["points_mm"].push_back(mm3(p));
    jv["radii_mm"] = nlohmann::ordered_json::array();
    for (double r : v.radii_m) jv["radii_mm"].push_back(std::round(r * 1e9) / 1e6);
    if (v.tangent_start) jv["tangent_start"] = dir3(*v.tangent_start);
    if (v.tangent_end) jv["tangent_end"] = dir3(*v.tangent_end);
    j["vessels"].push_back(jv);
  }
  j["access"]["position_mm"] = mm3(d.access_p_W);
  j["access"]["direction"] = dir3(d.access_dir_W);
  if (d.catheter_length_m) j["catheter_length_mm"] = *d.catheter_length_m * 1e3;
  j["c_arm"]["lao_deg"] = d.c_arm.lao_deg;
  j["c_arm"]["cranial_deg"] = d.c_arm.cranial_deg;
  j["c_arm"]["sid_mm"] = d.c_arm.sid_m * 1e3;
  j["c_arm"]["sod_mm"] = d.c_arm.sod_m * 1e3;
  j["c_arm"]["detector_mm"] = d.c_arm.detector_m * 1e3;
  if (d.c_arm.isocentre_W) j["c_arm"]["isocentre_mm"] = mm3(*d.c_arm.isocentre_W);
  j["display"]["width_px"] = d.display.width_px;
  j["display"]["height_px"] = d.display.height_px;
  j["display"]["frame_rate_hz"] = d.display.frame_rate_hz;
  // one line per innermost number array ([x, y, z], radii) keeps files readable
  const std::string text = j.dump(2);
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '[') {
      size_t k = i + 1;
      bool numbers = true;
      while (k < text.size() && text[k] != ']') {
        const char c = text[k];
        if (!(std::isdigit(static_cast<unsigned char>(c)) || std::isspace(static_cast<unsigned char>(c)) || c == ',' ||
              c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E')) {
          numbers = false;
          break;
        }
        ++k;
      }
      if (numbers && k < text.size()) {
        out += '[';
        bool space = false;
        for (size_t m = i + 1; m < k; ++m) {
          const char c = text[m];
          if (std::isspace(static_cast<unsigned char>(c))) { space = true; continue; }
          if (space && out.back() == ',') out += ' ';
          space = false;
          out += c;
        }
        out += ']';
        i = k;
        continue;
      }
    }
    out += text[i];
  }
  return out + "\n";
}

}  // namespace cathlab::vesselio
