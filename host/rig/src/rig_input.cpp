#include "cathlab/rig/rig_input.hpp"

namespace cathlab::rig {

RigInput::RigInput(LinkConfig link, Calibration cal, TrackerConfig tracker)
    : link_(std::move(link)), tracker_(std::move(cal), tracker) {}

const RigState& RigInput::update() {
  RigSample s;
  while (link_.pop(s)) {
    tracker_.apply(s);
    ++samples_;
  }
  return tracker_.state();
}

std::string RigInput::calibration_source() const {
  const Calibration& active = tracker_.calibration();
  const LinkStats st = link_.stats();
  if (tracker_.requested().source == CalibrationSource::kNominal && st.have_info && st.info.device_uid == active.device_uid) {
    return describe_calibration(nominal_calibration(st.info));
  }
  return describe_calibration(active);
}

}  // namespace cathlab::rig
