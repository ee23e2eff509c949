#include "cathlab/rig/rig_state.hpp"

#include <cstdlib>
#include <stdexcept>

namespace cathlab::rig {

RigTracker::RigTracker(Calibration cal, TrackerConfig cfg) : cal_(std::move(cal)), cfg_(cfg) {
  validate(cal_);
  if (cfg_.max_counts_per_sample <= 0) throw std::invalid_argument("TrackerConfig.max_counts_per_sample: must be > 0");
}

void RigTracker::apply(const RigSample& s) {
  if (!have_ref_ || s.epoch != epoch_) {
    if (have_ref_) ++rezeros_;
  } else {
    const std::int64_t di = count_delta(ref_insertion_, s.insertion);
    const std::int64_t dt = count_delta(ref_twist_, s.twist);
    const std::int64_t limit = cfg_.max_counts_per_sample * (1 + static_cast<std::int64_t>(s.lost_before));
    if (std::llabs(di) > limit || std::llabs(dt) > limit) {
      ++discontinuities_;
    } else {
      state_.insertion_counts += di;
      state_.twist_counts += dt;
    }
  }
  have_ref_ = true;
  epoch_ = s.epoch;
  ref_insertion_ = s.insertion;
  ref_twist_ = s.twist;
  state_.inputs = s.inputs;
  state_.status = s.status;
  state_.seq = s.seq;
  state_.t_us = s.t_us;
  state_.valid = true;
  update_units();
}

void RigTracker::zero() {
  state_.insertion_counts = 0;
  state_.twist_counts = 0;
  update_units();
}

void RigTracker::set_calibration(const Calibration& cal) {
  validate(cal);
  cal_ = cal;
  update_units();
}

void RigTracker::update_units() {
  state_.insertion = cal_.insertion_mm(state_.insertion_counts);
  state_.twist = cal_.twist_rad(state_.twist_counts);
}

}  // namespace cathlab::rig
