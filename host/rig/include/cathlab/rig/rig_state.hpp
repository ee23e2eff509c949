// rig_state — the rig as the simulation sees it: insertion [mm] and twist [rad], held while
// the link is down and re-zeroed (never jumping) when it comes back.
//
// Position is kept as an exact int64 count per axis, advanced by the wrap-safe delta between
// consecutive samples of one epoch (cathlab::count_delta); mm and rad come from the
// calibration at read-out. At an epoch change (reconnect, device restart) the first sample
// only sets the reference: the held position continues from there. A delta larger than the
// plausible motion since the last sample (max_counts_per_sample · (1 + lost)) is treated the
// same way — a device-side zero or counter glitch — and counted, instead of moving the
// catheter by it.
//
// The scales in use: a nominal calibration (no file) follows the box the samples come from —
// the first sample that names a box (RigSample::device_uid and its nominal scales) sets them,
// and a box with other scales re-sets them. A file is used as given unless
// calibration_problem() objects for the connected box (flagged bad, made on another box) and
// it was not forced: then the box's nominal scales are used and problem() says why. When the
// scales change with the box, the held position is carried over in mm (rounded to a count of
// the new scale), so the motion does not jump; set_calibration() keeps the counts.
#pragma once

#include <cstdint>

#include "cathlab/rig/calibration.hpp"
#include "cathlab/rig/link.hpp"

namespace cathlab::rig {

struct RigState {
  std::int64_t insertion_counts{0};  // since the tracker started (or zero())
  std::int64_t twist_counts{0};
  Millimetres insertion{};
  Radians twist{};
  std::uint32_t inputs{0};
  std::uint32_t status{0};
  std::uint32_t seq{0};
  TimeUs t_us{0};
  bool valid{false};  // at least one sample seen
};

struct TrackerConfig {
  std::int64_t max_counts_per_sample{5000};  // beyond this, a step is a discontinuity, not motion
};

class RigTracker {
 public:
  // the default: nominal, following the connected box (the box design's until a sample names one)
  explicit RigTracker(Calibration cal = nominal_until_connected(), TrackerConfig cfg = {});

  void apply(const RigSample& s);
  // the current position becomes zero
  void zero();
  void set_calibration(const Calibration& cal);

  const RigState& state() const { return state_; }
  // the scales in use (see above); requested() is the calibration the tracker was given
  const Calibration& calibration() const { return active_; }
  const Calibration& requested() const { return cal_; }
  // non-empty while the given file is not used (refused) or used against calibration_problem()
  // (forced): the message names the file and the boxes
  const std::string& problem() const { return problem_; }
  std::uint64_t rezeros() const { return rezeros_; }          // epoch changes absorbed
  std::uint64_t discontinuities() const { return discontinuities_; }  // implausible steps absorbed

 private:
  void update_units();
  void choose_scales(bool carry_position);
  Calibration cal_;
  Calibration active_;
  std::string problem_;
  std::uint32_t device_uid_{0};  // box of the last sample that named one
  double device_mm_per_count_{0.0};
  double device_rad_per_count_{0.0};
  TrackerConfig cfg_;
  RigState state_;
  bool have_ref_{false};
  std::uint32_t epoch_{0};
  Counts ref_insertion_{};
  Counts ref_twist_{};
  std::uint64_t rezeros_{0};
  std::uint64_t discontinuities_{0};
};

}  // namespace cathlab::rig
