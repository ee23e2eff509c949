// command — host commands: decode from the rx bytes, apply, answer.
//
// Bytes go through the shared HostCommandDecoder (COBS + CRC-32 + nanopb), so garbage, a
// truncated frame or a flipped bit never reaches here; each frame it throws away is counted
// as a rejected command. A command that decodes but cannot be applied (rate out of range, no
// axis, bench motion on a real board, bench FIFO full) is rejected the same way. A rejection
// raises the sticky STATUS_COMMAND_REJECTED and changes nothing else: the stream goes on.
#include "cathlab_fw/app.hpp"

#include <cstring>
#include <type_traits>

namespace cathlab::fw {

void App::handle_rx() {
  std::uint8_t buf[32];
  for (;;) {
    const std::size_t n = board_uart_read(buf, sizeof buf);
    if (n == 0) break;
    for (std::size_t i = 0; i < n; ++i) {
      if (decoder_.push(buf[i])) {
        handle_command(decoder_.message());
        continue;
      }
      // a frame the decoder threw away (bad COBS, CRC, protobuf, no body, mid-frame start) is
      // flagged in byte order, so a clear_status later in the same batch clears it
      const std::uint32_t errors = decoder_.stats().errors();
      if (errors != decoder_errors_seen_) {
        status_.raise(Fault::kCommandRejected, errors - decoder_errors_seen_);
        decoder_errors_seen_ = errors;
      }
    }
  }
}

void App::handle_command(const wire::HostCommand& cmd) {
  switch (cmd.which_body) {
    case cathlab_rig_HostCommand_request_info_tag:
      send_info();
      break;
    case cathlab_rig_HostCommand_set_rate_tag: {
      const std::uint32_t r = cmd.body.set_rate.rate_hz;
      if (r < kMinRateHz || r > kMaxRateHz) return reject();
      rate_hz_ = r;
      // takes effect at the next tick boundary; debounce follows each snapshot's period
      board_sample_timer_set_period(period_of_rate(r));
      break;
    }
    case cathlab_rig_HostCommand_zero_tag: {
      // proto3 enums are open: nanopb stores any wire value (54, say) in the C enum, and
      // loading an enum outside its range is UB (the compiler may drop this check), so the
      // value is read through its underlying integer type
      std::underlying_type_t<cathlab_rig_Axis> axis = 0;
      static_assert(sizeof axis == sizeof cmd.body.zero.axis);
      std::memcpy(&axis, &cmd.body.zero.axis, sizeof axis);
      if (axis != cathlab_rig_Axis_AXIS_INSERTION && axis != cathlab_rig_Axis_AXIS_TWIST &&
          axis != cathlab_rig_Axis_AXIS_BOTH)
        return reject();
      for (int a = 0; a < kAxes; ++a) {
        if ((static_cast<std::uint32_t>(axis) & (1u << a)) == 0) continue;
        // the latched index position moves with the new origin
        index_counts_[a] = static_cast<std::int32_t>(static_cast<std::uint32_t>(index_counts_[a]) -
                                                     static_cast<std::uint32_t>(counter_[a].counts()));
        counter_[a].zero();
      }
      break;
    }
    case cathlab_rig_HostCommand_start_stream_tag:
      streaming_.store(true, std::memory_order_relaxed);
      send_info();
      break;
    case cathlab_rig_HostCommand_stop_stream_tag:
      streaming_.store(false, std::memory_order_relaxed);
      break;
    case cathlab_rig_HostCommand_ping_tag:
      send_pong(cmd.body.ping.token);
      break;
    case cathlab_rig_HostCommand_clear_status_tag:
      status_.clear();
      break;
    case cathlab_rig_HostCommand_bench_motion_tag: {
      if (!board_->bench_encoder) return reject();
      const auto& m = cmd.body.bench_motion;
      BenchSegment seg;
      seg.delta[kInsertion] = m.insertion_delta_counts;
      seg.delta[kTwist] = m.twist_delta_counts;
      seg.samples = m.samples;
      seg.inputs = m.inputs & (cathlab_rig_InputBit_INPUT_PEDAL_FLUORO | cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);
      if (!bench_.push(seg)) return reject();
      break;
    }
    default:
      // a body this firmware does not know (newer host): decoded, but not applicable
      return reject();
  }
  ++commands_ok_;
}

}  // namespace cathlab::fw
