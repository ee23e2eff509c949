#include "cathlab/rig/recording.hpp"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace cathlab::rig {
namespace {

constexpr const char* kColumns =
    "# host_ns seq t_us insertion_counts twist_counts inputs status sample_period_us epoch lost_before\n";

// a DeviceInfo string as one token (board ids are slugs; whitespace would split the line)
std::string token(const char* s) {
  std::string t = s[0] != '\0' ? s : "-";
  for (char& c : t) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '=') c = '_';
  }
  return t;
}

std::string device_line(const wire::DeviceInfo& i) {
  char uid[16];
  std::snprintf(uid, sizeof uid, "%08x", i.device_uid);
  std::ostringstream o;
  o << "device board_id=" << token(i.board_id) << " firmware=" << token(i.firmware_version)
    << " protocol=" << i.protocol_version << " uid=" << uid << " insertion_counts_per_rev=" << i.insertion_counts_per_rev
    << " twist_counts_per_rev=" << i.twist_counts_per_rev << " insertion_wheel_diameter_um=" << i.insertion_wheel_diameter_um
    << " twist_sleeve_teeth=" << i.twist_sleeve_teeth << " twist_encoder_teeth=" << i.twist_encoder_teeth
    << " rate_hz=" << i.sample_rate_hz << '\n';
  return o.str();
}

template <class T>
T field(const std::string& tok, const std::string& where, const char* name, int base = 10) {
  T v{};
  const auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v, base);
  if (ec != std::errc() || p != tok.data() + tok.size()) {
    throw std::runtime_error(where + name + ": not a valid value: '" + tok + "'");
  }
  return v;
}

void copy_string(char* dst, std::size_t cap, const std::string& v) {
  const std::string t = v == "-" ? "" : v;
  std::snprintf(dst, cap, "%s", t.c_str());
}

// "device key=value ...": keys this build does not know are skipped (a newer writer's)
wire::DeviceInfo parse_device(const std::string& line, const std::string& where) {
  wire::DeviceInfo i = cathlab_rig_DeviceInfo_init_zero;
  std::istringstream ls(line);
  std::string kv;
  ls >> kv;  // "device"
  while (ls >> kv) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) throw std::runtime_error(where + "device: '" + kv + "' is not key=value");
    const std::string k = kv.substr(0, eq);
    const std::string v = kv.substr(eq + 1);
    if (k == "board_id") copy_string(i.board_id, sizeof i.board_id, v);
    else if (k == "firmware") copy_string(i.firmware_version, sizeof i.firmware_version, v);
    else if (k == "protocol") i.protocol_version = field<std::uint32_t>(v, where, "device protocol");
    else if (k == "uid") i.device_uid = field<std::uint32_t>(v, where, "device uid", 16);
    else if (k == "insertion_counts_per_rev") i.insertion_counts_per_rev = field<std::uint32_t>(v, where, "device insertion_counts_per_rev");
    else if (k == "twist_counts_per_rev") i.twist_counts_per_rev = field<std::uint32_t>(v, where, "device twist_counts_per_rev");
    else if (k == "insertion_wheel_diameter_um") i.insertion_wheel_diameter_um = field<std::uint32_t>(v, where, "device insertion_wheel_diameter_um");
    else if (k == "twist_sleeve_teeth") i.twist_sleeve_teeth = field<std::uint32_t>(v, where, "device twist_sleeve_teeth");
    else if (k == "twist_encoder_teeth") i.twist_encoder_teeth = field<std::uint32_t>(v, where, "device twist_encoder_teeth");
    else if (k == "rate_hz") i.sample_rate_hz = field<std::uint32_t>(v, where, "device rate_hz");
  }
  return i;
}

}  // namespace

RecordingWriter::RecordingWriter(const std::string& path) : out_(path), path_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  out_ << kRecordingMagic << ' ' << kRecordingVersion << '\n';
}

void RecordingWriter::device(const wire::DeviceInfo& info) {
  std::string line = device_line(info);
  if (line == last_device_) return;
  out_ << line << kColumns;
  last_device_ = std::move(line);
  device_uid_ = info.device_uid;
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

void RecordingWriter::write(const RigSample& s) {
  if (count_ == 0) {
    first_ns_ = s.arrival_ns;
    if (last_device_.empty()) out_ << kColumns;
  }
  out_ << (s.arrival_ns - first_ns_) << ' ' << s.seq << ' ' << s.t_us << ' ' << s.insertion.raw << ' ' << s.twist.raw
       << ' ' << s.inputs << ' ' << s.status << ' ' << s.sample_period_us << ' ' << s.epoch << ' ' << s.lost_before
       << '\n';
  ++count_;
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

void RecordingWriter::flush() { out_.flush(); }

Recording parse_recording(const std::string& text, const std::string& origin) {
  Recording rec;
  std::istringstream in(text);
  std::string line;
  int lineno = 1;
  if (!std::getline(in, line)) throw std::runtime_error(origin + ": empty file");
  {
    std::istringstream hs(line);
    std::string magic;
    int version = 0;
    if (!(hs >> magic >> version) || magic != kRecordingMagic) {
      throw std::runtime_error(origin + ":1: not a rig recording (expected '" + std::string(kRecordingMagic) + " " +
                               std::to_string(kRecordingVersion) + "')");
    }
    if (version < kOldestRecordingVersion || version > kRecordingVersion) {
      throw std::runtime_error(origin + ":1: recording version " + std::to_string(version) + ", this build reads " +
                               std::to_string(kOldestRecordingVersion) + ".." + std::to_string(kRecordingVersion));
    }
    rec.version = version;
  }
  static const char* names[] = {"host_ns", "seq", "t_us", "insertion_counts", "twist_counts", "inputs", "status",
                                "sample_period_us", "epoch", "lost_before"};
  std::uint32_t uid = 0;
  double mm_per_count = 0.0;
  double rad_per_count = 0.0;
  // the writer ends every line: one without its newline at the end of the file was cut
  const bool cut = !text.empty() && text.back() != '\n';
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = origin + ":" + std::to_string(lineno) + ": ";
    if (cut && in.peek() == std::char_traits<char>::eof()) {
      rec.truncated = true;
      rec.warnings.push_back({lineno, "incomplete last line (the recording was cut off, e.g. the recorder was "
                                      "killed): dropped; the " + std::to_string(rec.samples.size()) +
                                      " samples before it are kept"});
      break;
    }
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("device", 0) == 0) {
      if (rec.version < 2) throw std::runtime_error(where + "a device line in a version 1 recording");
      const wire::DeviceInfo info = parse_device(line, where);
      const Calibration n = nominal_calibration(info);
      uid = info.device_uid;
      mm_per_count = n.insertion.scale;
      rad_per_count = n.twist.scale;
      rec.devices.push_back(info);
      continue;
    }
    std::istringstream ls(line);
    std::string tok[11];
    int n = 0;
    while (n < 11 && ls >> tok[n]) ++n;
    if (n != 10) throw std::runtime_error(where + "expected 10 columns, found " + std::to_string(n));
    RigSample s;
    s.arrival_ns = field<std::int64_t>(tok[0], where, names[0]);
    s.seq = field<std::uint32_t>(tok[1], where, names[1]);
    s.t_us = field<std::uint64_t>(tok[2], where, names[2]);
    s.insertion = Counts(field<std::int32_t>(tok[3], where, names[3]));
    s.twist = Counts(field<std::int32_t>(tok[4], where, names[4]));
    s.inputs = field<std::uint32_t>(tok[5], where, names[5]);
    s.status = field<std::uint32_t>(tok[6], where, names[6]);
    s.sample_period_us = field<std::uint32_t>(tok[7], where, names[7]);
    s.epoch = field<std::uint32_t>(tok[8], where, names[8]);
    s.lost_before = field<std::uint32_t>(tok[9], where, names[9]);
    s.device_uid = uid;
    s.nominal_mm_per_count = mm_per_count;
    s.nominal_rad_per_count = rad_per_count;
    rec.samples.push_back(s);
    rec.lines.push_back(lineno);
  }
  return rec;
}

Recording read_recording(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_recording(ss.str(), path);
}

std::vector<RecordingIssue> check_recording(const Recording& rec, const TrackerConfig& limits) {
  std::vector<RecordingIssue> out;
  const auto& v = rec.samples;
  auto line_of = [&](std::size_t i) { return i < rec.lines.size() ? rec.lines[i] : 0; };
  std::size_t prev = 0;  // the last in-order sample of the segment
  for (std::size_t i = 1; i < v.size(); ++i) {
    const RigSample& p = v[prev];
    const RigSample& s = v[i];
    if (s.epoch != p.epoch || s.device_uid != p.device_uid) {
      prev = i;  // a new connection: seq and counts start afresh
      continue;
    }
    const std::int64_t d = static_cast<std::int32_t>(s.seq - p.seq);
    const std::int64_t want = 1 + std::int64_t{s.lost_before};
    const std::string at = "seq " + std::to_string(s.seq) + " after seq " + std::to_string(p.seq) + " (line " +
                           std::to_string(line_of(prev)) + ")";
    if (d == 0) {
      out.push_back({line_of(i), "duplicated line: " + at});
      continue;
    }
    if (d < 0) {
      out.push_back({line_of(i), "line out of order: " + at});
      continue;
    }
    if (d > want && i + 1 < v.size() && v[i + 1].epoch == s.epoch) {
      const std::int64_t dn = static_cast<std::int32_t>(v[i + 1].seq - p.seq);
      if (dn > 0 && dn < d) {
        out.push_back({line_of(i), "lines " + std::to_string(line_of(i)) + " and " + std::to_string(line_of(i + 1)) +
                                       " swapped: seq " + std::to_string(s.seq) + " before seq " +
                                       std::to_string(v[i + 1].seq)});
        prev = i;
        ++i;
        continue;
      }
    }
    if (d > want) {
      out.push_back({line_of(i), std::to_string(d - want) + " line(s) missing: " + at + " with lost_before " +
                                     std::to_string(s.lost_before)});
    } else if (d < want) {
      out.push_back({line_of(i), "lost_before " + std::to_string(s.lost_before) + " but " + at});
    }
    const std::int64_t limit = limits.max_counts_per_sample * d;
    const std::int64_t di = count_delta(p.insertion, s.insertion);
    const std::int64_t dt = count_delta(p.twist, s.twist);
    if (std::llabs(di) > limit || std::llabs(dt) > limit) {
      out.push_back({line_of(i), "count jump: insertion " + std::to_string(di) + ", twist " + std::to_string(dt) +
                                     " counts in " + std::to_string(d) + " frame(s) (at most " + std::to_string(limit) +
                                     " is motion)"});
    }
    if (s.arrival_ns < p.arrival_ns) {
      out.push_back({line_of(i), "host time goes back: " + at});
    }
    prev = i;
  }
  return out;
}

Calibration recording_nominal(const Recording& rec) {
  if (!rec.devices.empty()) return nominal_calibration(rec.devices.front());
  Calibration c = nominal_calibration(wire::DeviceInfo{});
  c.origin = "the box design (a version " + std::to_string(rec.version) + " recording names no box)";
  c.fallback.clear();
  return c;
}

std::vector<ReplayPoint> replay(const std::vector<RigSample>& samples, const Calibration& cal) {
  RigTracker tracker(cal);
  std::vector<ReplayPoint> out;
  out.reserve(samples.size());
  for (const auto& s : samples) {
    tracker.apply(s);
    const RigState& st = tracker.state();
    out.push_back({st.seq, st.t_us, st.insertion.value, st.twist.value, st.inputs});
  }
  return out;
}

std::uint64_t trajectory_hash(const std::vector<ReplayPoint>& points) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  };
  for (const auto& q : points) {
    mix(&q.seq, sizeof q.seq);
    mix(&q.t_us, sizeof q.t_us);
    mix(&q.insertion_mm, sizeof q.insertion_mm);
    mix(&q.twist_rad, sizeof q.twist_rad);
    mix(&q.inputs, sizeof q.inputs);
  }
  return h;
}

void record(Link& link, RecordingWriter& w, const RecordLimits& limits) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto done = [&] {
    if (limits.frames > 0 && w.count() >= limits.frames) return true;
    if (limits.stop != nullptr && limits.stop->load()) return true;
    return limits.duration_s > 0 &&
           std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(limits.duration_s);
  };
  while (!done()) {
    RigSample s;
    // one sample at a time, so a frame limit is met exactly
    while (!done() && link.pop(s)) {
      if (s.device_uid != w.device_uid() || w.count() == 0) {
        const LinkStats st = link.stats();
        if (st.have_info) w.device(st.info);
      }
      w.write(s);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  w.flush();
}

std::string why_no_samples(const LinkStats& st) {
  std::string s = "the link was " + std::string(link_state_name(st.state)) + " (" + std::to_string(st.open_failures) +
                  " failed opens, " + std::to_string(st.handshake_failures) + " failed handshakes, " +
                  std::to_string(st.connects) + " connects, " + std::to_string(st.frames) + " frames)";
  if (st.state == LinkState::kIncompatible) s += ": the device's protocol is not this host's";
  if (!st.last_error.empty()) s += "; last error: " + st.last_error;
  return s;
}

}  // namespace cathlab::rig
