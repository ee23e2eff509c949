// motion — what moves the simulated rig's encoders: a built-in demo pattern, a script, or a
// recording. A source is asked, once per device sample, for the absolute encoder position at
// device time t (counts since the source's start); the simulated rig moves the device by the
// difference, so keyboard steps and bench_motion add on top.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cathlab/rig/link.hpp"
#include "cathlab/units.hpp"

namespace cathlab::rig {

struct MotionSample {
  std::int64_t insertion_counts{0};
  std::int64_t twist_counts{0};
  std::uint32_t inputs{0};  // InputBit levels (pedals)
};

class MotionSource {
 public:
  virtual ~MotionSource() = default;
  // position at t_us after the start; false once the source has nothing more (the rig holds)
  virtual bool at(TimeUs t_us, MotionSample& out) = 0;
};

// slow push/pull sine (amplitude, period) and a twist ramp: a rig that visibly moves
class DemoMotion final : public MotionSource {
 public:
  DemoMotion(double insertion_amplitude_counts = 4000.0, double period_s = 8.0, double twist_counts_per_s = 600.0)
      : amp_(insertion_amplitude_counts), period_s_(period_s), twist_rate_(twist_counts_per_s) {}
  bool at(TimeUs t_us, MotionSample& out) override;

 private:
  double amp_;
  double period_s_;
  double twist_rate_;
};

// a script of constant-velocity segments, one per line:
//   <duration_s> <insertion_mm_per_s> <twist_deg_per_s> [pedals]
// pedals: '-' none, 'f' fluoro, 'c' contrast, 'fc' both. '#' starts a comment. Converted to
// counts with the rig's nominal scales (mm_per_count, rad_per_count).
struct ScriptSegment {
  double duration_s{0.0};
  double insertion_mm_per_s{0.0};
  double twist_deg_per_s{0.0};
  std::uint32_t inputs{0};
};
// throws std::runtime_error naming the line and field
std::vector<ScriptSegment> parse_motion_script(const std::string& text, const std::string& origin = "script");
std::vector<ScriptSegment> load_motion_script(const std::string& path);

class ScriptMotion final : public MotionSource {
 public:
  ScriptMotion(std::vector<ScriptSegment> segments, double mm_per_count, double rad_per_count, bool loop = false);
  bool at(TimeUs t_us, MotionSample& out) override;
  double duration_s() const { return total_s_; }

 private:
  std::vector<ScriptSegment> seg_;
  std::vector<double> start_s_;
  std::vector<double> start_ins_;  // counts at segment start
  std::vector<double> start_tw_;
  double total_s_{0.0};
  double end_ins_{0.0};  // counts at the end of one lap
  double end_tw_{0.0};
  double mm_per_count_;
  double rad_per_count_;
  bool loop_;
};

// plays recorded samples back at their recorded device times (relative to the first)
class RecordedMotion final : public MotionSource {
 public:
  explicit RecordedMotion(std::vector<RigSample> samples, bool loop = false);
  bool at(TimeUs t_us, MotionSample& out) override;

 private:
  std::vector<RigSample> s_;
  std::vector<std::int64_t> ins_;  // unwrapped counts relative to the first sample
  std::vector<std::int64_t> tw_;
  std::size_t i_{0};
  bool loop_;
};

}  // namespace cathlab::rig
