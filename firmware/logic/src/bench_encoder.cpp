#include "cathlab_fw/bench_encoder.hpp"

namespace cathlab::fw {
namespace {

// floor division for the index search (c++ '/' truncates toward zero)
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

}  // namespace

void BenchEncoder::advance() {
  if (!active_) {
    if (!queue_.pop(seg_)) return;
    active_ = true;
    k_ = 0;
    for (int a = 0; a < kAxes; ++a) start_[a] = pos_[a];
    inputs_ = seg_.inputs;
  }
  ++k_;
  const std::uint32_t s = seg_.samples == 0 ? 1u : seg_.samples;
  for (int a = 0; a < kAxes; ++a) {
    const std::int64_t off = static_cast<std::int64_t>(seg_.delta[a]) * k_ / s;  // truncates toward 0
    step_axis(a, static_cast<std::int32_t>(start_[a] + off));
  }
  if (k_ >= s) active_ = false;
}

void BenchEncoder::step_axis(int a, std::int32_t to) {
  const std::int32_t from = pos_[a];
  pos_[a] = to;
  if (cpr_[a] == 0 || to == from) return;
  // last multiple of cpr in (from, to] moving up, or in [to, from) moving down
  const std::int64_t c = cpr_[a];
  std::int64_t m;
  if (to > from) {
    m = floor_div(to, c) * c;
    if (m <= from) return;
  } else {
    m = -floor_div(-static_cast<std::int64_t>(to), c) * c;  // ceil(to / c) * c
    if (m >= from) return;
  }
  index_[a] = true;
  index_raw_[a] = static_cast<std::uint32_t>(static_cast<std::int32_t>(m)) & 0xFFFFu;
}

bool BenchEncoder::take_index(Axis a, std::uint32_t* raw_at_index) {
  if (!index_[a]) return false;
  index_[a] = false;
  *raw_at_index = index_raw_[a];
  return true;
}

}  // namespace cathlab::fw
