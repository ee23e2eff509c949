#include "cathlab/rig/recording.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace cathlab::rig {

RecordingWriter::RecordingWriter(const std::string& path) : out_(path), path_(path) {
  if (!out_) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  out_ << kRecordingMagic << ' ' << kRecordingVersion << '\n'
       << "# host_ns seq t_us insertion_counts twist_counts inputs status sample_period_us epoch lost_before\n";
}

void RecordingWriter::write(const RigSample& s) {
  if (count_ == 0) first_ns_ = s.arrival_ns;
  out_ << (s.arrival_ns - first_ns_) << ' ' << s.seq << ' ' << s.t_us << ' ' << s.insertion.raw << ' ' << s.twist.raw
       << ' ' << s.inputs << ' ' << s.status << ' ' << s.sample_period_us << ' ' << s.epoch << ' ' << s.lost_before
       << '\n';
  ++count_;
  if (!out_) throw std::runtime_error(path_ + ": write failed");
}

void RecordingWriter::flush() { out_.flush(); }

namespace {

template <class T>
T field(const std::string& tok, const std::string& where, const char* name) {
  T v{};
  const auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc() || p != tok.data() + tok.size()) {
    throw std::runtime_error(where + name + ": not a valid value: '" + tok + "'");
  }
  return v;
}

}  // namespace

std::vector<RigSample> parse_recording(const std::string& text, const std::string& origin) {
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
    if (version != kRecordingVersion) {
      throw std::runtime_error(origin + ":1: recording version " + std::to_string(version) + ", this build reads " +
                               std::to_string(kRecordingVersion));
    }
  }
  static const char* names[] = {"host_ns", "seq", "t_us", "insertion_counts", "twist_counts", "inputs", "status",
                                "sample_period_us", "epoch", "lost_before"};
  std::vector<RigSample> out;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string tok[11];
    int n = 0;
    while (n < 11 && ls >> tok[n]) ++n;
    const std::string where = origin + ":" + std::to_string(lineno) + ": ";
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
    out.push_back(s);
  }
  return out;
}

std::vector<RigSample> read_recording(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_recording(ss.str(), path);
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

}  // namespace cathlab::rig
