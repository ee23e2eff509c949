#include "cathlab/rig/rig_input.hpp"

#include <cstdio>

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

std::string RigInput::calibration_warning() const {
  const LinkStats st = link_.stats();
  const std::uint32_t want = tracker_.calibration().device_uid;
  if (!st.have_info || want == 0 || st.info.device_uid == want) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "calibration was made on box %08x, connected box is %08x: recalibrate", want,
                st.info.device_uid);
  return buf;
}

}  // namespace cathlab::rig
