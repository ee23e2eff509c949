#include "cathlab/session/log.hpp"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cathlab::session {

std::uint64_t fnv1a(std::uint64_t h, const double* v, std::size_t n) {
  const auto* b = reinterpret_cast<const unsigned char*>(v);
  for (std::size_t i = 0; i < n * sizeof(double); ++i) {
    h ^= b[i];
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

// the record formats, shared by write_log and the journal; false if the write failed
bool put_header(std::FILE* f, const SessionLog& log) {
  bool ok = std::fprintf(f, "cathlab-session-log %d\nscene %s\ncatheters", kSessionLogVersion, log.scene.c_str()) > 0;
  for (const auto& c : log.catheters) ok = std::fprintf(f, " %s", c.c_str()) > 0 && ok;
  ok = std::fprintf(f, "\nimage %d %d %a\n", log.width, log.height, log.frame_hz) > 0 && ok;
  if (log.wall_friction != 0.0) ok = std::fprintf(f, "friction %a\n", log.wall_friction) > 0 && ok;
  return ok;
}
bool put_step(std::FILE* f, const StepRecord& s) {
  return std::fprintf(f, "s %" PRId64 " %d %d %a %a %u %u %a %a %a\n", s.step, s.catheter, s.reset ? 1 : 0,
                      s.target_inserted_m, s.target_twist_rad, s.inputs, s.rig_seq, s.tip_W.x(), s.tip_W.y(),
                      s.tip_W.z()) > 0;
}
bool put_frame(std::FILE* f, const FrameRecord& r) {
  return std::fprintf(f, "f %" PRId64 " %a %" PRId64 " %d %d %d %a %a %a %a %a %a %d %u\n", r.frame, r.t_s, r.step,
                      r.fluoro ? 1 : 0, r.inject ? 1 : 0, r.roadmap ? 1 : 0, r.carm.lao_rad, r.carm.cranial_rad,
                      r.carm.field_m, r.carm.isocentre_m.x(), r.carm.isocentre_m.y(), r.carm.isocentre_m.z(),
                      static_cast<int>(r.link), r.rig_status) > 0;
}
bool put_trajectory(std::FILE* f, std::uint64_t hash) {
  return std::fprintf(f, "trajectory %016" PRIx64 "\n", hash) > 0;
}

}  // namespace

void write_log(const std::string& path, const SessionLog& log) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error(path + ": cannot write the session log");
  bool ok = put_header(f, log);
  for (const auto& s : log.steps) ok = put_step(f, s) && ok;
  for (const auto& r : log.frames) ok = put_frame(f, r) && ok;
  ok = put_trajectory(f, log.trajectory_hash) && ok;
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path + ": write failed");
}

LogJournal::~LogJournal() {
  if (f_) std::fclose(f_);  // an unfinished journal stays a truncated log
}

void LogJournal::open(const std::string& path, const SessionLog& head) {
  if (f_) std::fclose(f_);
  path_ = path;
  failed_ = false;
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot write the session log");
  failed_ = !put_header(f_, head);
  flush();
}

void LogJournal::step(const StepRecord& s) {
  if (f_) failed_ = !put_step(f_, s) || failed_;
}

void LogJournal::frame(const FrameRecord& r) {
  if (f_) failed_ = !put_frame(f_, r) || failed_;
}

void LogJournal::flush() {
  if (f_ && std::fflush(f_) != 0) failed_ = true;
}

void LogJournal::finish(std::uint64_t trajectory_hash) {
  if (!f_) return;
  failed_ = !put_trajectory(f_, trajectory_hash) || failed_;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!closed || failed_) throw std::runtime_error(path_ + ": write failed");
}

namespace {

struct Fields {
  std::vector<std::string> v;
  std::string where;
  const std::string& at(std::size_t i, const char* name) const {
    if (i >= v.size()) throw std::runtime_error(where + ": missing field '" + name + "'");
    return v[i];
  }
  double d(std::size_t i, const char* name) const {
    const std::string& s = at(i, name);
    char* end = nullptr;
    const double x = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(x))
      throw std::runtime_error(where + ": field '" + name + "' is not a finite number: '" + s + "'");
    return x;
  }
  long long i(std::size_t k, const char* name) const {
    const std::string& s = at(k, name);
    char* end = nullptr;
    const long long x = std::strtoll(s.c_str(), &end, 10);
    if (end == s.c_str() || *end != '\0') throw std::runtime_error(where + ": field '" + name + "' is not an integer: '" + s + "'");
    return x;
  }
};

}  // namespace

SessionLog parse_log(const std::string& text_in, const std::string& origin, bool allow_truncated) {
  SessionLog log;
  // a run that died may have left half a line at the end: a truncated log ends at its last
  // whole line
  const bool whole = text_in.empty() || text_in.back() == '\n';
  const bool complete = text_in.find("\ntrajectory ") != std::string::npos;
  const std::string text =
      (!whole && !complete && allow_truncated) ? text_in.substr(0, text_in.rfind('\n') + 1) : text_in;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool magic = false, have_hash = false;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    Fields f;
    f.where = origin + ":" + std::to_string(n);
    std::istringstream ls(line);
    for (std::string w; ls >> w;) f.v.push_back(w);
    const std::string& k = f.v[0];
    if (!magic) {
      if (k != "cathlab-session-log") throw std::runtime_error(f.where + ": not a cathlab session log");
      const std::int64_t version = f.i(1, "version");
      if (version != kSessionLogVersion) {
        throw std::runtime_error(f.where + ": session log version " + std::to_string(version) +
                                 (version > kSessionLogVersion ? " is newer than this cathlab reads (version " +
                                                                     std::to_string(kSessionLogVersion) + "): update cathlab"
                                                               : " is not one this cathlab reads (version " +
                                                                     std::to_string(kSessionLogVersion) + ")"));
      }
      magic = true;
    } else if (k == "scene") {
      log.scene = f.at(1, "scene");
    } else if (k == "catheters") {
      log.catheters.assign(f.v.begin() + 1, f.v.end());
    } else if (k == "image") {
      log.width = static_cast<int>(f.i(1, "width"));
      log.height = static_cast<int>(f.i(2, "height"));
      log.frame_hz = f.d(3, "frame_hz");
    } else if (k == "friction") {
      log.wall_friction = f.d(1, "wall_friction");
      if (!(log.wall_friction >= 0.0)) throw std::runtime_error(f.where + ": field 'wall_friction' must be >= 0");
    } else if (k == "s") {
      StepRecord s;
      s.step = f.i(1, "step");
      s.catheter = static_cast<int>(f.i(2, "catheter"));
      s.reset = f.i(3, "reset") != 0;
      s.target_inserted_m = f.d(4, "target_inserted_m");
      s.target_twist_rad = f.d(5, "target_twist_rad");
      s.inputs = static_cast<std::uint32_t>(f.i(6, "inputs"));
      s.rig_seq = static_cast<std::uint32_t>(f.i(7, "rig_seq"));
      s.tip_W = {f.d(8, "tip_x"), f.d(9, "tip_y"), f.d(10, "tip_z")};
      if (s.catheter < 0 || s.catheter >= static_cast<int>(log.catheters.size()))
        throw std::runtime_error(f.where + ": field 'catheter' out of range");
      if (s.step != static_cast<std::int64_t>(log.steps.size()))
        throw std::runtime_error(f.where + ": field 'step' out of order");
      log.steps.push_back(s);
    } else if (k == "f") {
      FrameRecord r;
      r.frame = f.i(1, "frame");
      r.t_s = f.d(2, "t_s");
      r.step = f.i(3, "step");
      r.fluoro = f.i(4, "fluoro") != 0;
      r.inject = f.i(5, "inject") != 0;
      r.roadmap = f.i(6, "roadmap") != 0;
      r.carm.lao_rad = f.d(7, "lao");
      r.carm.cranial_rad = f.d(8, "cranial");
      r.carm.field_m = f.d(9, "field");
      r.carm.isocentre_m = {f.d(10, "iso_x"), f.d(11, "iso_y"), f.d(12, "iso_z")};
      const long long link = f.i(13, "link");
      if (link < 0 || link > static_cast<int>(render::LinkStatus::kLost)) throw std::runtime_error(f.where + ": field 'link' out of range");
      r.link = static_cast<render::LinkStatus>(link);
      if (f.v.size() > 14) {
        const long long st = f.i(14, "rig_status");
        if (st < 0 || st > 0xffffffffLL) throw std::runtime_error(f.where + ": field 'rig_status' out of range");
        r.rig_status = static_cast<std::uint32_t>(st);
      }
      if (r.step >= static_cast<std::int64_t>(log.steps.size()))
        throw std::runtime_error(f.where + ": field 'step' refers to a step not in the log");
      log.frames.push_back(r);
    } else if (k == "trajectory") {
      log.trajectory_hash = std::strtoull(f.at(1, "hash").c_str(), nullptr, 16);
      have_hash = true;
    } else {
      throw std::runtime_error(f.where + ": unknown record '" + k + "'");
    }
  }
  if (!magic) throw std::runtime_error(origin + ": empty session log");
  if (log.catheters.empty()) throw std::runtime_error(origin + ": no 'catheters' line");
  if (!have_hash) {
    if (!allow_truncated) throw std::runtime_error(origin + ": no 'trajectory' line (log truncated?)");
    log.truncated = true;
  }
  return log;
}

SessionLog read_log(const std::string& path, bool allow_truncated) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the session log");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_log(ss.str(), path, allow_truncated);
}

}  // namespace cathlab::session
