// recording — rig samples with host timestamps, in a text file that diffs and greps well:
//
//   cathlab-rig-recording 2
//   device board_id=cathlab-sim firmware=0.1.0 protocol=1 uid=5100cafe insertion_counts_per_rev=4096 ...
//   # host_ns seq t_us insertion_counts twist_counts inputs status sample_period_us epoch lost_before
//   0 1042 1042000 512 -30 0 0 1000 1 0
//   ...
//
// host_ns is the sample's arrival time on the host relative to the first sample. A `device`
// line holds the DeviceInfo of the box the samples after it came from (written before the
// first sample and again when another box connects), so replay knows the box's nominal scales
// and uid. Version 1 files (no device lines) are still read; their samples name no box.
//
// Replay feeds the samples through a RigTracker in file order — no clock, no threads — so the
// same file and calibration give the same trajectory bit for bit (trajectory_hash() checks it).
#pragma once

#include <atomic>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/rig_state.hpp"

namespace cathlab::rig {

constexpr const char* kRecordingMagic = "cathlab-rig-recording";
constexpr int kRecordingVersion = 2;
constexpr int kOldestRecordingVersion = 1;

class RecordingWriter {
 public:
  explicit RecordingWriter(const std::string& path);  // throws std::runtime_error
  // a device line for the box the next samples come from (nothing if it is the last one written)
  void device(const wire::DeviceInfo& info);
  void write(const RigSample& s);
  void flush();
  std::uint64_t count() const { return count_; }
  std::uint32_t device_uid() const { return device_uid_; }  // of the last device line; 0 = none

 private:
  std::ofstream out_;
  std::string path_;
  std::int64_t first_ns_{0};
  std::uint64_t count_{0};
  std::string last_device_;
  std::uint32_t device_uid_{0};
};

// a line of the file and what is wrong with it
struct RecordingIssue {
  int line{0};
  std::string what;
};

struct Recording {
  int version{0};
  // stamped with the box of the device line before them (RigSample::device_uid, nominal scales)
  std::vector<RigSample> samples;
  std::vector<int> lines;                 // file line of each sample
  std::vector<wire::DeviceInfo> devices;  // every device line, in file order
  // an incomplete last line (the writer was killed mid-line) is dropped, not an error
  bool truncated{false};
  std::vector<RecordingIssue> warnings;
};

// throws std::runtime_error naming the line and column
Recording read_recording(const std::string& path);
Recording parse_recording(const std::string& text, const std::string& origin = "recording");

// damage a recording can carry and still parse: within an epoch seq must advance by exactly
// 1 + lost_before (a repeat is a duplicated line, a step back lines out of order, a larger
// step deleted lines) and counts by no more than the tracker's plausible motion
// (TrackerConfig::max_counts_per_sample per frame); host time must not go back. Each issue
// names the file line. A recording made by `cathlab rig record` has none.
std::vector<RecordingIssue> check_recording(const Recording& rec, const TrackerConfig& limits = {});

// the calibration a replay of `rec` uses without a calibration file: the nominal scales of its
// first device line, or (version 1: no DeviceInfo) the box design's, with origin saying so
Calibration recording_nominal(const Recording& rec);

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

// what `cathlab rig record` does: pops the link's samples into the writer (a device line
// whenever the box changes) until `frames` samples are written (exactly: 0 = no limit),
// `duration_s` passed (0 = none) or *stop is set
struct RecordLimits {
  std::uint64_t frames{0};
  double duration_s{0.0};
  const std::atomic<bool>* stop{nullptr};
};
void record(Link& link, RecordingWriter& w, const RecordLimits& limits);

// why a link delivered no samples, from its statistics: its state, what it got through
// (opens, handshakes, frames) and its last error
std::string why_no_samples(const LinkStats& st);

}  // namespace cathlab::rig
