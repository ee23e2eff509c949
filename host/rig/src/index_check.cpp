#include "cathlab/rig/index_check.hpp"

#include <cstdlib>

#include "rig.pb.h"

namespace cathlab::rig {

void IndexChecker::set_counts_per_rev(std::uint32_t insertion, std::uint32_t twist) {
  cfg_.insertion_counts_per_rev = insertion;
  cfg_.twist_counts_per_rev = twist;
}

void IndexChecker::apply(const RigSample& s) {
  if (have_epoch_ && s.epoch != epoch_) {
    grid_[0].set = false;
    grid_[1].set = false;
  }
  have_epoch_ = true;
  epoch_ = s.epoch;
  if ((s.inputs & cathlab_rig_InputBit_INPUT_INSERTION_INDEX) != 0) pulse(0, s.insertion_index, cfg_.insertion_counts_per_rev);
  if ((s.inputs & cathlab_rig_InputBit_INPUT_TWIST_INDEX) != 0) pulse(1, s.twist_index, cfg_.twist_counts_per_rev);
}

void IndexChecker::pulse(int axis, Counts latched, std::uint32_t cpr) {
  IndexAxisStats& a = axis_[axis];
  Grid& g = grid_[axis];
  ++a.pulses;
  a.last_latched = latched.raw;
  a.have_latch = true;
  if (!g.set) {
    g.set = true;
    g.origin = latched;
    return;
  }
  if (cpr == 0) return;
  // wrap-safe distance from the grid's origin, folded into [-cpr/2, cpr/2)
  const std::int64_t c = cpr;
  std::int64_t off = count_delta(g.origin, latched) % c;
  if (off < 0) off += c;
  if (off >= (c + 1) / 2) off -= c;
  if (std::llabs(off) > a.spread_counts) a.spread_counts = std::llabs(off);
  if (std::llabs(off) > cfg_.tolerance_counts) {
    ++a.violations;
    a.last_violation_offset = off;
  }
}

std::string describe_index(const IndexAxisStats& a, std::uint32_t counts_per_rev) {
  if (a.pulses == 0) return "no index pulse yet";
  std::string s = std::to_string(a.pulses) + (a.pulses == 1 ? " pulse" : " pulses") + ", last latched at " +
                  std::to_string(a.last_latched);
  if (counts_per_rev == 0) return s + " (counts per rev unknown: not checked)";
  if (a.violations == 0) return s + ", on the grid of " + std::to_string(counts_per_rev) + " counts/rev (spread " +
                                std::to_string(a.spread_counts) + " counts)";
  return s + ", " + std::to_string(a.violations) + " OFF the grid of " + std::to_string(counts_per_rev) +
         " counts/rev (last off by " + std::to_string(a.last_violation_offset) + " counts)";
}

std::string check_index_pass(const IndexAxisStats& before, const IndexAxisStats& after, std::int64_t counts,
                             std::uint32_t counts_per_rev) {
  if (counts_per_rev == 0) return "counts per rev unknown: index not checked";
  const std::uint64_t seen = after.pulses - before.pulses;
  const std::uint64_t revs = static_cast<std::uint64_t>(std::llabs(counts)) / counts_per_rev;
  // a pass of r.x revolutions crosses r or r + 1 index positions, depending on where it starts
  const std::uint64_t most = revs + (static_cast<std::uint64_t>(std::llabs(counts)) % counts_per_rev != 0 ? 1 : 0);
  std::string why;
  if (seen < revs || seen > most) {
    why = std::to_string(seen) + " index pulses for " + std::to_string(std::llabs(counts)) + " counts (" +
          std::to_string(revs) + (most != revs ? " or " + std::to_string(most) : "") +
          " expected at one per revolution): check the Z line";
  }
  const std::uint64_t off = after.violations - before.violations;
  if (off > 0) {
    why += (why.empty() ? "" : "; ") + std::to_string(off) + " pulses off the grid (last by " +
           std::to_string(after.last_violation_offset) + " counts)";
  }
  return why;
}

}  // namespace cathlab::rig
