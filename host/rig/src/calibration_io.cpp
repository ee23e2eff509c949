#include "cathlab/rig/calibration_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cathlab::rig {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& origin, const std::string& field, const std::string& what) {
  throw CalibrationFileError(origin + ": " + field + ": " + what);
}

const json& member(const json& obj, const char* key, const std::string& path, const std::string& origin) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(origin, path + key, "missing");
  return *it;
}

double number(const json& obj, const char* key, const std::string& path, const std::string& origin) {
  const json& v = member(obj, key, path, origin);
  if (!v.is_number()) fail(origin, path + key, "must be a number, got " + std::string(v.type_name()));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(origin, path + key, "must be finite");
  return d;
}

double number_or(const json& obj, const char* key, double dflt, const std::string& path, const std::string& origin) {
  return obj.contains(key) ? number(obj, key, path, origin) : dflt;
}

AxisCalibration axis(const json& root, const char* name, const char* scale_key, const std::string& origin) {
  const json& a = member(root, name, "", origin);
  const std::string path = std::string(name) + ".";
  if (!a.is_object()) fail(origin, name, "must be an object");
  AxisCalibration c;
  c.scale = number(a, scale_key, path, origin);
  if (c.scale <= 0.0) fail(origin, path + scale_key, "must be > 0 (direction carries the sign)");
  const double dir = number(a, "direction", path, origin);
  if (dir != 1.0 && dir != -1.0) fail(origin, path + "direction", "must be 1 or -1");
  c.direction = static_cast<int>(dir);
  c.repeatability = number_or(a, "repeatability", 0.0, path, origin);
  if (c.repeatability < 0.0) fail(origin, path + "repeatability", "must be >= 0");
  c.slip = number_or(a, "slip", 0.0, path, origin);
  if (c.slip < 0.0 || c.slip > 1.0) fail(origin, path + "slip", "must be in [0, 1]");
  const double passes = number_or(a, "passes", 0.0, path, origin);
  if (passes < 0.0 || passes != std::floor(passes) || passes > 1e6) fail(origin, path + "passes", "must be a whole number >= 0");
  c.passes = static_cast<int>(passes);
  return c;
}

json axis_json(const AxisCalibration& a, const char* scale_key) {
  json j;
  j[scale_key] = a.scale;
  j["direction"] = a.direction;
  j["repeatability"] = a.repeatability;
  j["slip"] = a.slip;
  j["passes"] = a.passes;
  return j;
}

}  // namespace

Calibration parse_calibration(const std::string& text, const std::string& origin) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (1e999): both bad files
    throw CalibrationFileError(origin + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) throw CalibrationFileError(origin + ": top level must be a JSON object");
  const json& fmt = member(root, "format", "", origin);
  if (!fmt.is_string() || fmt.get<std::string>() != kCalibrationFormat) {
    fail(origin, "format", std::string("must be \"") + kCalibrationFormat + "\"");
  }
  const double version = number(root, "version", "", origin);
  if (version != kCalibrationVersion) {
    fail(origin, "version", "is " + json(version).dump() + ", this build reads " + std::to_string(kCalibrationVersion));
  }
  Calibration c;
  c.insertion = axis(root, "insertion", "mm_per_count", origin);
  c.twist = axis(root, "twist", "rad_per_count", origin);
  if (root.contains("device_uid")) {
    const json& u = root["device_uid"];
    if (!u.is_number_unsigned() || u.get<std::uint64_t>() > 0xFFFFFFFFull) {
      fail(origin, "device_uid", "must be an unsigned 32-bit integer");
    }
    c.device_uid = u.get<std::uint32_t>();
  }
  if (root.contains("note")) {
    if (!root["note"].is_string()) fail(origin, "note", "must be a string");
    c.note = root["note"].get<std::string>();
  }
  if (root.contains("flagged_bad")) {
    if (!root["flagged_bad"].is_boolean()) fail(origin, "flagged_bad", "must be true or false");
    c.flagged_bad = root["flagged_bad"].get<bool>();
  }
  c.source = CalibrationSource::kFile;
  c.origin = origin;
  return c;
}

Calibration load_calibration(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw CalibrationFileError(path + ": cannot open: " + std::strerror(errno));
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_calibration(ss.str(), path);
}

std::string calibration_to_json(const Calibration& c) {
  validate(c);
  json root;
  root["format"] = kCalibrationFormat;
  root["version"] = kCalibrationVersion;
  root["device_uid"] = c.device_uid;
  root["note"] = c.note;
  root["flagged_bad"] = c.flagged_bad;
  root["insertion"] = axis_json(c.insertion, "mm_per_count");
  root["twist"] = axis_json(c.twist, "rad_per_count");
  return root.dump(2) + "\n";
}

void save_calibration(const std::string& path, const Calibration& c) {
  const std::string text = calibration_to_json(c);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) throw CalibrationFileError(tmp + ": cannot write: " + std::strerror(errno));
    f << text;
    if (!f) throw CalibrationFileError(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw CalibrationFileError(path + ": cannot replace: " + std::strerror(errno));
  }
}

}  // namespace cathlab::rig
