// recording — rig samples with host timestamps, in a text file that diffs and greps well:
//
//   cathlab-rig-recording 1
//   # host_ns seq t_us insertion_counts twist_counts inputs status sample_period_us epoch lost_before
//   0 1042 1042000 512 -30 0 0 1000 1 0
//   ...
//
// host_ns is the sample's arrival time on the host relative to the first sample. Replay feeds
// the samples through a RigTracker in file order — no clock, no threads — so the same file and
// calibration give the same trajectory bit for bit (trajectory_hash() checks it).
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/rig_state.hpp"

namespace cathlab::rig {

constexpr const char* kRecordingMagic = "cathlab-rig-recording";
constexpr int kRecordingVersion = 1;

class RecordingWriter {
 public:
  explicit RecordingWriter(const std::string& path);  // throws std::runtime_error
  void write(const RigSample& s);
  void flush();
  std::uint64_t count() const { return count_; }

 private:
  std::ofstream out_;
  std::string path_;
  std::int64_t first_ns_{0};
  std::uint64_t count_{0};
};

// throws std::runtime_error naming the line and column
std::vector<RigSample> read_recording(const std::string& path);
std::vector<RigSample> parse_recording(const std::string& text, const std::string& origin = "recording");

// one replayed step
struct ReplayPoint {
  std::uint32_t seq;
  TimeUs t_us;
  double insertion_mm;
  double twist_rad;
  std::uint32_t inputs;
};

std::vector<ReplayPoint> replay(const std::vector<RigSample>& samples, const Calibration& cal);
// FNV-1a over the exact bits of every point
std::uint64_t trajectory_hash(const std::vector<ReplayPoint>& points);

}  // namespace cathlab::rig
