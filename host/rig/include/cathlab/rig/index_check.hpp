// index_check — is each encoder's index (Z) pulse arriving once per revolution at the same count?
//
// The device flags an index pulse in RigFrame.inputs (INPUT_*_INDEX, one frame) and latches the
// count at it (RigFrame.*_index_counts). Fed every sample, IndexChecker counts the pulses per
// axis and checks that consecutive latched counts of one epoch differ by a whole number of
// revolutions: (latched − first latched) mod counts_per_rev within ±tolerance. A latch off
// that grid is a violation (a noisy Z line, a slipping encoder disc, a wrong counts_per_rev);
// spread is the largest offset seen. A new epoch (reconnect, device restart) starts a new grid:
// the device's counters restarted.
#pragma once

#include <cstdint>
#include <string>

#include "cathlab/rig/link.hpp"

namespace cathlab::rig {

struct IndexAxisStats {
  std::uint64_t pulses{0};          // index pulses seen
  std::int64_t last_latched{0};     // latched count of the last pulse (device counts)
  bool have_latch{false};
  std::int64_t spread_counts{0};    // largest |offset| from the first pulse's grid [counts]
  std::uint64_t violations{0};      // pulses off the grid by more than the tolerance
  std::int64_t last_violation_offset{0};
};

struct IndexCheckConfig {
  std::uint32_t insertion_counts_per_rev{0};  // 0: no grid check for that axis (pulses still counted)
  std::uint32_t twist_counts_per_rev{0};
  // x4 decoding gates Z with A/B: a latch may land a few counts off depending on the direction
  std::int64_t tolerance_counts{2};
};

class IndexChecker {
 public:
  explicit IndexChecker(IndexCheckConfig cfg = {}) : cfg_(cfg) {}
  // the device's counts per rev (DeviceInfo), e.g. once the link has it
  void set_counts_per_rev(std::uint32_t insertion, std::uint32_t twist);
  void apply(const RigSample& s);

  const IndexAxisStats& insertion() const { return axis_[0]; }
  const IndexAxisStats& twist() const { return axis_[1]; }
  const IndexCheckConfig& config() const { return cfg_; }

 private:
  struct Grid {
    bool set{false};
    Counts origin{};
  };
  void pulse(int axis, Counts latched, std::uint32_t cpr);
  IndexCheckConfig cfg_;
  IndexAxisStats axis_[2];
  Grid grid_[2];
  std::uint32_t epoch_{0};
  bool have_epoch_{false};
};

// "12 pulses, last at 49152, on the grid (spread 0 counts)" or "... 3 OFF the grid of 4096
// counts/rev (last off by 17 counts)"
std::string describe_index(const IndexAxisStats& a, std::uint32_t counts_per_rev);

// one pulse per encoder revolution over a pass of `counts` counts: the pulses seen during the
// pass (after − before) must be the revolutions crossed (|counts| / cpr, rounded either way) and
// none off the grid. Empty if so, else the reason.
std::string check_index_pass(const IndexAxisStats& before, const IndexAxisStats& after, std::int64_t counts,
                             std::uint32_t counts_per_rev);

}  // namespace cathlab::rig
