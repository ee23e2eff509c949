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
  explicit RigTracker(Calibration cal = nominal_calibration(4096, 4096), TrackerConfig cfg = {});

  void apply(const RigSample& s);
  // the current position becomes zero
  void zero();
  void set_calibration(const Calibration& cal);

  const RigState& state() const { return state_; }
  const Calibration& calibration() const { return cal_; }
  std::uint64_t rezeros() const { return rezeros_; }          // epoch changes absorbed
  std::uint64_t discontinuities() const { return discontinuities_; }  // implausible steps absorbed

 private:
  void update_units();
  Calibration cal_;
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
