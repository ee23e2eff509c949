#include "cathlab_fw/app.hpp"

namespace cathlab::fw {
namespace {

void tick_trampoline(void* app, std::uint64_t t_us, std::uint32_t period_us) {
  static_cast<App*>(app)->on_tick(t_us, period_us);
}

}  // namespace

void App::init() {
  board_ = &board_info();
  bench_.set_counts_per_rev(board_->counts_per_rev);
  const std::uint8_t bits = board_->bench_encoder ? BenchEncoder::kCounterBits : board_->counter_bits;
  for (int a = 0; a < kAxes; ++a) {
    const std::uint32_t raw0 = board_->bench_encoder ? bench_.raw(static_cast<Axis>(a))
                                                     : board_encoder_raw(static_cast<Axis>(a));
    counter_[a].reset(bits, raw0);
  }
  debounce_.set_period(period_of_rate(rate_hz_));
  if (board_reset_was_watchdog()) status_.raise(Fault::kWatchdogReset);

  lead_pending_ = true;
  // the announcement (led by a delimiter, like every reply: the host's deframer starts clean)
  send_info();

  board_sample_timer_start(period_of_rate(rate_hz_), tick_trampoline, this);
}

void App::on_tick(std::uint64_t t_us, std::uint32_t period_us) {
  const std::uint32_t tick = tick_isr_++;
  // full queue: leave the latches alone (the next kept tick collects the index pulse) and let
  // the hole in the tick numbers tell the main loop
  if (snapshots_.size() >= kSnapshotQueue) return;
  Snapshot s;
  s.tick = tick;
  s.t_us = t_us;
  s.period_us = period_us;
  s.streaming = streaming_.load(std::memory_order_relaxed);
  if (board_->bench_encoder) {
    if (s.streaming) bench_.advance();
    for (int a = 0; a < kAxes; ++a) {
      const Axis ax = static_cast<Axis>(a);
      s.raw[a] = bench_.raw(ax);
      if (bench_.take_index(ax, &s.index_raw[a])) s.index_mask |= static_cast<std::uint8_t>(1u << a);
    }
    s.inputs_raw = bench_.inputs();
  } else {
    for (int a = 0; a < kAxes; ++a) {
      const Axis ax = static_cast<Axis>(a);
      s.raw[a] = board_encoder_raw(ax);
      if (board_index_take(ax, &s.index_raw[a])) s.index_mask |= static_cast<std::uint8_t>(1u << a);
    }
    s.inputs_raw = board_inputs_raw();
  }
  snapshots_.push(s);
}

void App::poll() {
  handle_rx();
  status_.raise(Fault::kUartOverrun, board_uart_take_errors());
  Snapshot s;
  while (snapshots_.pop(s)) process(s);
  if (watchdog_.should_feed(ticks_processed_)) board_watchdog_feed();
}

}  // namespace cathlab::fw
