// rig_input — what the simulation loop holds: a Link plus a RigTracker. Call update() once
// per step; it drains the queue into the tracker and returns the state in mm / rad, which
// holds (link_up() false) while the rig is away and continues without a jump when it returns.
#pragma once

#include <string>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/rig_state.hpp"

namespace cathlab::rig {

class RigInput {
 public:
  RigInput(LinkConfig link, Calibration cal, TrackerConfig tracker = {});
  void start() { link_.start(); }
  void stop() { link_.stop(); }

  // drains every queued sample; returns the latest state
  const RigState& update();
  const RigState& state() const { return tracker_.state(); }
  bool link_up() const { return link_.state() == LinkState::kStreaming; }
  std::uint64_t samples() const { return samples_; }

  // non-empty when the calibration file is not used on the connected box (flagged bad, made on
  // another box: its nominal scales are used instead) or used anyway by force (RigTracker::problem)
  std::string calibration_warning() const { return tracker_.problem(); }
  // the scales in use, in words (describe_calibration), naming the connected box for nominal ones
  std::string calibration_source() const;

  Link& link() { return link_; }
  RigTracker& tracker() { return tracker_; }

 private:
  Link link_;
  RigTracker tracker_;
  std::uint64_t samples_{0};
};

}  // namespace cathlab::rig
