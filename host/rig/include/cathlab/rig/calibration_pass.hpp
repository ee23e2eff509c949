// calibration_pass — the guided passes of `cathlab rig calibrate`: when a pass may start and end,
// and whether what it read is plausible before it goes into the fit (calibration.hpp).
//
// A pass's start and end counts are read only once the rig is still: the counts have not changed
// for `still_ms` while samples kept arriving (no samples is no data, not stillness). The guide
// asks the user to hold still, waits for that, reads the count and only then says "now push",
// so motion that starts early cannot cut into the pass.
//
// A pass is rejected, with the reason, when it cannot be a pass of the asked-for motion: no
// counts, less than half or more than twice the counts the nominal scale expects (motion
// before the start was read, the wrong mark, a slipping wheel beyond calibrating), or the
// opposite sign to the passes already accepted (pushed or turned the wrong way).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cathlab/rig/calibration.hpp"

namespace cathlab::rig {

class StillnessDetector {
 public:
  explicit StillnessDetector(int still_ms = 300, std::uint64_t min_samples = 10);
  // the host clock [ns], the latest count and the number of samples seen so far; true once the
  // count has held for still_ms over at least min_samples new samples
  bool feed(std::int64_t now_ns, std::int64_t counts, std::uint64_t samples);
  void reset() { started_ = false; }

 private:
  std::int64_t still_ns_;
  std::uint64_t min_samples_;
  bool started_{false};
  std::int64_t since_ns_{0};
  std::int64_t counts_{0};
  std::uint64_t samples_at_since_{0};
};

struct PassVerdict {
  bool accepted{false};
  std::string reason;  // why not (empty if accepted)
};

// counts: the pass's signed counts; expected_counts: what the nominal scale predicts for the
// pass's motion (> 0); accepted: the passes kept so far (their sign is the expected direction)
PassVerdict judge_pass(std::int64_t counts, double expected_counts, const std::vector<CalibrationPass>& accepted);

}  // namespace cathlab::rig
