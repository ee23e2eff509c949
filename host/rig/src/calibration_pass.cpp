#include "cathlab/rig/calibration_pass.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace cathlab::rig {

StillnessDetector::StillnessDetector(int still_ms, std::uint64_t min_samples)
    : still_ns_(std::int64_t{still_ms} * 1000000), min_samples_(min_samples) {}

bool StillnessDetector::feed(std::int64_t now_ns, std::int64_t counts, std::uint64_t samples) {
  if (!started_ || counts != counts_) {
    started_ = true;
    since_ns_ = now_ns;
    counts_ = counts;
    samples_at_since_ = samples;
    return false;
  }
  return now_ns - since_ns_ >= still_ns_ && samples - samples_at_since_ >= min_samples_;
}

PassVerdict judge_pass(std::int64_t counts, double expected_counts, const std::vector<CalibrationPass>& accepted) {
  PassVerdict v;
  char buf[200];
  const double n = std::fabs(static_cast<double>(counts));
  if (counts == 0) {
    v.reason = "no counts: the wheel did not turn (or the encoder is not connected)";
  } else if (n < 0.5 * expected_counts) {
    std::snprintf(buf, sizeof buf,
                  "only %lld counts where the nominal scale expects about %.0f: the motion started before the start "
                  "was read, or stopped short of the mark",
                  static_cast<long long>(counts), expected_counts);
    v.reason = buf;
  } else if (n > 2.0 * expected_counts) {
    std::snprintf(buf, sizeof buf, "%lld counts where the nominal scale expects about %.0f: past the mark?",
                  static_cast<long long>(counts), expected_counts);
    v.reason = buf;
  } else if (!accepted.empty() && (counts > 0) != (accepted.front().counts > 0)) {
    std::snprintf(buf, sizeof buf, "%lld counts: the other way round from the %zu pass(es) before (moved backwards?)",
                  static_cast<long long>(counts), accepted.size());
    v.reason = buf;
  }
  v.accepted = v.reason.empty();
  return v;
}

}  // namespace cathlab::rig
