// sim_board — the firmware's App on a board made of host memory, for the simulated rig.
//
// The board interface (board.h) is implemented on one SimBoard object with no clock of its own:
// the caller moves time by firing the timer "interrupt" (tick()) at next_tick_us() and running
// the main loop (poll()), feeds encoder motion and pedal levels, hands rx bytes in and takes tx
// bytes out through two callbacks (so a caller can put a pty, a bounded buffer and fault
// injection behind them). Timer semantics are the real boards': a requested period is armed by
// the next tick and runs from the tick after (ARR preload). The encoders are 32-bit counters
// (like the F411's TIM2/TIM5) with an index pulse latched whenever a position crosses a multiple
// of counts_per_rev; with bench_encoder the App's own BenchEncoder moves them (HostCommand
// bench_motion, as on the qemu bench board) and move() is ignored. Watchdog and led do nothing.
//
// board.h is a set of free functions (one board per MCU); here every call into the App runs with
// a thread-local "current board", so several SimBoards can live in one process (one per thread
// at a time). The tick calls this board's App::on_tick directly rather than the handler the App
// registered, because that trampoline reaches the App through one global pointer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "cathlab_fw/app.hpp"
#include "cathlab_fw/board.h"

namespace cathlab::fw::sim {

struct SimBoardConfig {
  std::string board_id{"cathlab-sim"};
  std::uint32_t counts_per_rev[kAxes]{4096, 4096};
  std::uint32_t device_uid{0x5100cafe};
  std::uint32_t insertion_wheel_diameter_um{20000};  // the box's mechanics (hw-schematics/mechanics.json)
  std::uint32_t twist_sleeve_teeth{40};
  std::uint32_t twist_encoder_teeth{40};
  bool bench_encoder{false};           // encoders driven by bench_motion (the qemu bench board)
  std::size_t rx_ring_bytes{4096};     // bytes beyond it are lost and flagged (uart overrun)
};
// throws std::invalid_argument naming the field
void validate(const SimBoardConfig& c);

class SimBoard {
 public:
  using TxFree = std::function<std::size_t()>;
  using TxWrite = std::function<void(const std::uint8_t*, std::size_t)>;

  SimBoard(SimBoardConfig cfg, TxFree tx_free, TxWrite tx_write);
  ~SimBoard();
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;

  // reset: a fresh App boots at t_us (sends 0x00 + DeviceInfo, starts the timer); counters,
  // latches, rx ring and pedals start from zero
  void power_on(std::uint64_t t_us);

  // uart rx (the bytes arrive at the board's ring at once)
  void receive(const std::uint8_t* data, std::size_t n);
  // the sampling-timer interrupt at next_tick_us()
  void tick();
  // one main-loop pass at device time now_us (>= the last tick)
  void poll(std::uint64_t now_us);

  // encoder motion [counts] since the last call, and raw pedal levels (InputBit)
  void move(std::int64_t insertion_delta, std::int64_t twist_delta);
  void set_inputs(std::uint32_t levels) { inputs_ = levels; }

  std::uint64_t next_tick_us() const { return last_tick_us_ + period_running_; }
  std::uint32_t period_us() const { return period_running_; }
  bool app_running() const { return app_ != nullptr; }  // after the first power_on
  const App& app() const { return *app_; }
  const SimBoardConfig& config() const { return cfg_; }

  // board.h, on the current board (board.cpp-level glue, not for callers)
  struct Impl;

 private:
  friend struct Impl;
  SimBoardConfig cfg_;
  BoardInfo info_{};
  TxFree tx_free_;
  TxWrite tx_write_;
  std::unique_ptr<App> app_;
  std::uint64_t now_us_{0};
  std::uint64_t last_tick_us_{0};
  std::uint32_t period_running_{1000}, period_armed_{1000}, period_requested_{1000};
  std::int64_t pos_[kAxes]{};           // encoder positions [counts]
  bool index_[kAxes]{};
  std::uint32_t index_raw_[kAxes]{};
  std::uint32_t inputs_{0};
  std::deque<std::uint8_t> rx_;
  std::uint32_t rx_errors_{0};
};

}  // namespace cathlab::fw::sim
