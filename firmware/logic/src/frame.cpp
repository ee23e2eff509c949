// frame — per-tick processing in the main loop and the device -> host messages.
#include "cathlab_fw/app.hpp"

#include "cathlab/wire/protocol_version.hpp"

namespace cathlab::fw {
namespace {

constexpr std::uint32_t kIndexBit[kAxes] = {cathlab_rig_InputBit_INPUT_INSERTION_INDEX,
                                            cathlab_rig_InputBit_INPUT_TWIST_INDEX};

template <std::size_t N>
void copy_str(char (&dst)[N], const char* src) {
  std::size_t i = 0;
  for (; src[i] != '\0' && i + 1 < N; ++i) dst[i] = src[i];
  dst[i] = '\0';
}

}  // namespace

void App::process(const Snapshot& s) {
  // holes in the tick numbers are ticks the queue could not take
  if (have_tick_ && s.tick != next_tick_) {
    const std::uint32_t missed = s.tick - next_tick_;
    status_.raise(Fault::kSampleOverrun, missed);
    if (s.streaming) seq_ += missed;  // the host sees the loss as a seq gap
  }
  have_tick_ = true;
  next_tick_ = s.tick + 1;
  ++ticks_processed_;

  for (int a = 0; a < kAxes; ++a) {
    // index first: its latch lies between the previous reading and this one
    if (s.index_mask & (1u << a)) {
      index_counts_[a] = counter_[a].counts_at(s.index_raw[a]);
      index_pending_ |= kIndexBit[a];
    }
    if (!counter_[a].update(s.raw[a])) status_.raise(Fault::kEncoder);
  }
  debounce_.set_period(s.period_us);
  debounce_.update(s.inputs_raw);

  // heartbeat: slow blink when healthy, fast when a sticky flag is up, steady when idle
  // (shifts, not a 64-bit division: 2^18 us = 0.26 s, 2^16 us = 66 ms)
  const unsigned shift = status_.bits() != 0 ? 16u : 18u;
  board_status_led(!s.streaming || ((s.t_us >> shift) & 1u) == 0u);

  if (s.streaming) send_frame(s);
}

void App::send_frame(const Snapshot& s) {
  wire::DeviceMessage msg = cathlab_rig_DeviceMessage_init_zero;
  msg.which_body = cathlab_rig_DeviceMessage_frame_tag;
  wire::RigFrame& f = msg.body.frame;
  f.seq = seq_++;
  f.t_us = s.t_us;
  f.insertion_counts = counter_[kInsertion].counts();
  f.twist_counts = counter_[kTwist].counts();
  f.inputs = debounce_.levels() | index_pending_;
  f.sample_period_us = s.period_us;
  f.insertion_index_counts = index_counts_[kInsertion];
  f.twist_index_counts = index_counts_[kTwist];
  // status last: a frame that cannot be sent is flagged in the next one that can
  f.status = status_.bits();
  if (send(msg)) index_pending_ = 0;
}

void App::send_info() {
  wire::DeviceMessage msg = cathlab_rig_DeviceMessage_init_zero;
  msg.which_body = cathlab_rig_DeviceMessage_info_tag;
  wire::DeviceInfo& i = msg.body.info;
  i.protocol_version = wire::kProtocolVersion;
  copy_str(i.firmware_version, CATHLAB_FW_VERSION);
  copy_str(i.board_id, board_->board_id);
  i.insertion_counts_per_rev = board_->counts_per_rev[kInsertion];
  i.twist_counts_per_rev = board_->counts_per_rev[kTwist];
  i.insertion_wheel_diameter_um = board_->insertion_wheel_diameter_um;
  i.twist_sleeve_teeth = board_->twist_sleeve_teeth;
  i.twist_encoder_teeth = board_->twist_encoder_teeth;
  i.sample_rate_hz = rate_hz_;
  i.min_rate_hz = kMinRateHz;
  i.max_rate_hz = kMaxRateHz;
  i.device_uid = board_device_uid();
  i.status = status_.bits();
  i.streaming = streaming();
  send(msg, true);
}

void App::send_pong(std::uint32_t token) {
  wire::DeviceMessage msg = cathlab_rig_DeviceMessage_init_zero;
  msg.which_body = cathlab_rig_DeviceMessage_pong_tag;
  msg.body.pong.token = token;
  msg.body.pong.t_us = board_time_us();
  send(msg, true);
}

// replies (DeviceInfo, Pong) are led by a delimiter: a host that has just connected, or whose
// deframer was left mid-frame by line noise, decodes the reply instead of discarding it as the
// tail of a frame (for DeviceInfo that would cost a handshake retry). An idle delimiter is no
// error and costs one byte on rare messages; frames, sent back to back, need none.
// The first write after boot is led by one too, whatever it is: if the boot DeviceInfo did not
// fit the tx ring, the first frame must still reach a fresh host deframer whole.
bool App::send(const wire::DeviceMessage& msg, bool lead_delimiter) {
  std::uint8_t buf[1 + wire::kMaxDeviceFrameBytes];
  const std::size_t lead = (lead_delimiter || lead_pending_) ? 1u : 0u;
  buf[0] = wire::kDelimiter;
  const std::size_t n = wire::encode_device_message(msg, buf + lead, sizeof buf - lead);
  // n == 0 cannot happen with bounded fields; treat it like a full ring rather than assert
  if (n == 0 || board_uart_tx_free() < lead + n) {
    status_.raise(Fault::kTxDropped);
    return false;
  }
  board_uart_write(buf, lead + n);
  lead_pending_ = false;
  return true;
}

}  // namespace cathlab::fw
