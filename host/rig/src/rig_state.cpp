#include "cathlab/rig/rig_state.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace cathlab::rig {

RigTracker::RigTracker(Calibration cal, TrackerConfig cfg) : cal_(std::move(cal)), active_(cal_), cfg_(cfg) {
  validate(cal_);
  if (cfg_.max_counts_per_sample <= 0) throw std::invalid_argument("TrackerConfig.max_counts_per_sample: must be > 0");
}

void RigTracker::choose_scales(bool carry_position) {
  Calibration next = cal_;
  problem_.clear();
  if (device_mm_per_count_ > 0.0 && device_rad_per_count_ > 0.0) {
    const std::string why = calibration_problem(cal_, device_uid_);
    if (cal_.source == CalibrationSource::kNominal || (!why.empty() && !cal_.force)) {
      // the connected box's own nominal scales
      next.insertion = AxisCalibration{device_mm_per_count_, 1};
      next.twist = AxisCalibration{device_rad_per_count_, 1};
      next.device_uid = device_uid_;
      next.source = CalibrationSource::kNominal;
      if (cal_.source == CalibrationSource::kFile) {
        char uid[16];
        std::snprintf(uid, sizeof uid, "%08x", device_uid_);
        next.origin = std::string("box uid ") + uid + " (file refused)";
        problem_ = "not used: " + why;
      } else if (cal_.device_uid != device_uid_) {
        char uid[16];
        std::snprintf(uid, sizeof uid, "%08x", device_uid_);
        next.origin = std::string("DeviceInfo of box uid ") + uid;
        next.fallback.clear();
      }
    } else if (!why.empty()) {
      problem_ = "used anyway (--force-calibration): " + why;
    }
  }
  // another box: carry the held position over in mm / rad, so the catheter does not move
  const double ins_was = active_.insertion.value_per_count();
  const double tw_was = active_.twist.value_per_count();
  if (carry_position && ins_was != next.insertion.value_per_count()) {
    state_.insertion_counts =
        std::llround(static_cast<double>(state_.insertion_counts) * ins_was / next.insertion.value_per_count());
  }
  if (carry_position && tw_was != next.twist.value_per_count()) {
    state_.twist_counts =
        std::llround(static_cast<double>(state_.twist_counts) * tw_was / next.twist.value_per_count());
  }
  active_ = std::move(next);
  update_units();
}

void RigTracker::apply(const RigSample& s) {
  if (s.nominal_mm_per_count > 0.0 &&
      (s.device_uid != device_uid_ || s.nominal_mm_per_count != device_mm_per_count_ ||
       s.nominal_rad_per_count != device_rad_per_count_)) {
    device_uid_ = s.device_uid;
    device_mm_per_count_ = s.nominal_mm_per_count;
    device_rad_per_count_ = s.nominal_rad_per_count;
    choose_scales(true);
  }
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
  choose_scales(false);  // a new calibration of the same counts: they read differently now
}

void RigTracker::update_units() {
  state_.insertion = active_.insertion_mm(state_.insertion_counts);
  state_.twist = active_.twist_rad(state_.twist_counts);
}

}  // namespace cathlab::rig
