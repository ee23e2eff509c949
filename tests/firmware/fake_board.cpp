#include "fake_board.hpp"

#include <algorithm>

namespace fake {
namespace {
Board g_board;
}

Board& board() { return g_board; }
void reset() { g_board = Board{}; }

Decoded Host::drain() {
  Decoded d;
  auto& tx = g_board.tx;
  decoder_.feed(tx.data(), tx.size(), [&](const cathlab_rig_DeviceMessage& m) {
    switch (m.which_body) {
      case cathlab_rig_DeviceMessage_frame_tag: d.frames.push_back(m.body.frame); break;
      case cathlab_rig_DeviceMessage_info_tag: d.infos.push_back(m.body.info); break;
      case cathlab_rig_DeviceMessage_pong_tag: d.pongs.push_back(m.body.pong); break;
      default: break;
    }
  });
  g_board.tx_capacity += tx.size();  // the "uart" sent it: room again
  tx.clear();
  return d;
}

void Host::send_bytes(const std::vector<std::uint8_t>& b) {
  for (auto c : b) g_board.rx.push_back(c);
}

void Host::send(const cathlab_rig_HostCommand& cmd) {
  std::uint8_t buf[cathlab::wire::kMaxHostFrameBytes + 1];
  std::size_t off = 0;
  if (!sent_delimiter_) {
    buf[off++] = 0;
    sent_delimiter_ = true;
  }
  const std::size_t n = cathlab::wire::encode_host_command(cmd, buf + off, sizeof buf - off);
  send_bytes(std::vector<std::uint8_t>(buf, buf + off + n));
}

cathlab_rig_HostCommand cmd_start() {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_start_stream_tag;
  return c;
}
cathlab_rig_HostCommand cmd_stop() {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_stop_stream_tag;
  return c;
}
cathlab_rig_HostCommand cmd_info() {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_request_info_tag;
  return c;
}
cathlab_rig_HostCommand cmd_rate(std::uint32_t hz) {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_set_rate_tag;
  c.body.set_rate.rate_hz = hz;
  return c;
}
cathlab_rig_HostCommand cmd_zero(cathlab_rig_Axis axis) {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_zero_tag;
  c.body.zero.axis = axis;
  return c;
}
cathlab_rig_HostCommand cmd_ping(std::uint32_t token) {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_ping_tag;
  c.body.ping.token = token;
  return c;
}
cathlab_rig_HostCommand cmd_clear() {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_clear_status_tag;
  return c;
}
cathlab_rig_HostCommand cmd_bench(std::int32_t ins, std::int32_t tw, std::uint32_t samples, std::uint32_t inputs) {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = cathlab_rig_HostCommand_bench_motion_tag;
  c.body.bench_motion.insertion_delta_counts = ins;
  c.body.bench_motion.twist_delta_counts = tw;
  c.body.bench_motion.samples = samples;
  c.body.bench_motion.inputs = inputs;
  return c;
}

}  // namespace fake

// ---- board.h on the fake board ----

const cathlab::fw::BoardInfo& board_info() { return fake::board().info; }
std::uint32_t board_device_uid() { return fake::board().uid; }
bool board_reset_was_watchdog() { return fake::board().watchdog_reset; }
std::uint64_t board_time_us() { return fake::board().now_us; }
void board_sample_timer_start(std::uint32_t period_us, cathlab::fw::TickHandler handler, void* context) {
  auto& b = fake::board();
  b.period_us = b.armed_period_us = b.requested_period_us = period_us;
  b.handler = handler;
  b.handler_context = context;
  ++b.timer_starts;
}
void board_sample_timer_set_period(std::uint32_t period_us) { fake::board().requested_period_us = period_us; }
std::uint32_t board_encoder_raw(cathlab::fw::Axis axis) {
  auto& b = fake::board();
  const std::uint32_t mask = b.info.counter_bits >= 32 ? 0xFFFFFFFFu : ((1u << b.info.counter_bits) - 1u);
  return b.raw[axis] & mask;
}
bool board_index_take(cathlab::fw::Axis axis, std::uint32_t* raw_at_index) {
  auto& b = fake::board();
  if (!b.index[axis]) return false;
  b.index[axis] = false;
  const std::uint32_t mask = b.info.counter_bits >= 32 ? 0xFFFFFFFFu : ((1u << b.info.counter_bits) - 1u);
  *raw_at_index = b.index_raw[axis] & mask;
  return true;
}
std::uint32_t board_inputs_raw() { return fake::board().inputs; }
std::size_t board_uart_read(std::uint8_t* buf, std::size_t cap) {
  auto& rx = fake::board().rx;
  const std::size_t n = std::min(cap, rx.size());
  for (std::size_t i = 0; i < n; ++i) {
    buf[i] = rx.front();
    rx.pop_front();
  }
  return n;
}
std::size_t board_uart_tx_free() { return fake::board().tx_capacity; }
void board_uart_write(const std::uint8_t* data, std::size_t n) {
  auto& b = fake::board();
  b.tx.insert(b.tx.end(), data, data + n);
  b.tx_capacity -= n;
}
std::uint32_t board_uart_take_errors() {
  auto& b = fake::board();
  const std::uint32_t e = b.uart_errors;
  b.uart_errors = 0;
  return e;
}
void board_watchdog_feed() { ++fake::board().feeds; }
void board_status_led(bool on) { fake::board().led = on; }
