// board — the narrow hardware interface the firmware logic calls (TinyUSB's board_api.h).
//
// Each board folder (firmware/boards/<board>/) implements these functions on registers; the host
// tests implement them on a fake board (tests/firmware/fake_board.cpp). The logic never touches a
// register and never sees a vendor type, so the same code runs on the MCU and in the tests.
//
// Concurrency contract: the board calls the tick handler from its sampling-timer interrupt; every
// other function is called from the main loop, except board_encoder_raw / board_index_take /
// board_inputs_raw, which are called from the tick handler only.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cathlab::fw {

enum Axis : std::uint8_t { kInsertion = 0, kTwist = 1, kAxes = 2 };

// static description of a board, read once at start
struct BoardInfo {
  const char* board_id;                  // DeviceInfo.board_id, e.g. "cathlab-f411"
  std::uint8_t counter_bits;             // width of the hardware quadrature counters (16 or 32)
  std::uint32_t counts_per_rev[kAxes];   // quadrature counts per encoder revolution (x4)
  bool bench_encoder;                    // encoder source is the bench source driven by BenchMotion
  // the box's mechanics, reported in DeviceInfo so the host's nominal scales need no file
  std::uint32_t insertion_wheel_diameter_um;  // friction wheel's rolling diameter; 0 = unknown
  std::uint32_t twist_sleeve_teeth;           // pulley on the sleeve (turns with the catheter hub)
  std::uint32_t twist_encoder_teeth;          // pulley on the encoder shaft
};

// called from the sampling-timer interrupt once per period: t_us is the device time read in the
// interrupt, period_us the programmed length of the period that just ended. A period set with
// board_sample_timer_set_period is armed by the next tick (the only writer of the reload
// register, so there is no race with the running period) and runs from the tick after it.
// `context` is the pointer handed to board_sample_timer_start: the handler reaches its owner
// through it, so the logic keeps no process-wide pointer (several simulated boards in one host
// process boot on their own threads).
using TickHandler = void (*)(void* context, std::uint64_t t_us, std::uint32_t period_us);

}  // namespace cathlab::fw

// identity
const cathlab::fw::BoardInfo& board_info();
std::uint32_t board_device_uid();          // hash of the MCU's unique id
bool board_reset_was_watchdog();           // reset cause of this boot

// free-running device time [us]; monotonic, 64-bit
std::uint64_t board_time_us();

// sampling timer: starts calling handler(context, ...) every period_us; set_period requests a
// new period (in effect within two ticks, see TickHandler)
void board_sample_timer_start(std::uint32_t period_us, cathlab::fw::TickHandler handler, void* context);
void board_sample_timer_set_period(std::uint32_t period_us);

// encoders, tick handler only: the hardware counter (low counter_bits bits are meaningful), and
// the counter value latched by the last index pulse since the previous call (false if none)
std::uint32_t board_encoder_raw(cathlab::fw::Axis axis);
bool board_index_take(cathlab::fw::Axis axis, std::uint32_t* raw_at_index);

// raw (not debounced) pedal levels as InputBit flags (INPUT_PEDAL_*), tick handler only
std::uint32_t board_inputs_raw();

// uart: bytes received since the last call (from the board's rx ring), room in the tx ring, and
// queueing bytes for transmission (n <= board_uart_tx_free(), never blocks on real boards)
std::size_t board_uart_read(std::uint8_t* buf, std::size_t cap);
std::size_t board_uart_tx_free();
void board_uart_write(const std::uint8_t* data, std::size_t n);
// receive errors (hardware overrun, rx ring full, framing/noise) since the last call
std::uint32_t board_uart_take_errors();

// independent watchdog: must be fed regularly or the MCU resets
void board_watchdog_feed();

// status led (heartbeat / error)
void board_status_led(bool on);
