// fake_board — the board interface (firmware/logic/include/cathlab_fw/board.h) on plain memory,
// so host tests drive the firmware logic tick by tick: set counters, index latches and pedals,
// feed rx bytes, call tick() as the timer interrupt would, and decode what went to tx.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "cathlab/wire/codec.hpp"
#include "cathlab_fw/app.hpp"
#include "cathlab_fw/board.h"

namespace fake {

struct Board {
  cathlab::fw::BoardInfo info{"fake", 16, {2000, 4096}, false, 20000, 40, 40};
  std::uint32_t uid{0x12345678u};
  bool watchdog_reset{false};
  std::uint64_t now_us{0};
  std::uint32_t period_us{0};           // running period
  std::uint32_t armed_period_us{0};     // loaded into the timer at the next tick (ARR preload)
  std::uint32_t requested_period_us{0}; // set_period: armed by the next tick
  cathlab::fw::TickHandler handler{nullptr};
  void* handler_context{nullptr};
  int timer_starts{0};
  std::uint32_t raw[cathlab::fw::kAxes]{};
  bool index[cathlab::fw::kAxes]{};
  std::uint32_t index_raw[cathlab::fw::kAxes]{};
  std::uint32_t inputs{0};
  std::deque<std::uint8_t> rx;
  std::vector<std::uint8_t> tx;
  std::size_t tx_capacity{4096};        // room left in the "ring" (reset by drain())
  std::uint32_t uart_errors{0};
  std::uint32_t feeds{0};
  bool led{false};

  // one timer period: the interrupt fires at the end of the running period and, like the real
  // boards' timer interrupts, arms a requested period for the period after the one starting
  void tick() {
    now_us += period_us;
    const std::uint32_t ended = period_us;
    period_us = armed_period_us;
    armed_period_us = requested_period_us;
    handler(handler_context, now_us, ended);
  }
};

Board& board();   // the one fake board (reset by reset())
void reset();     // fresh board with defaults

// host side of the link: frames written so far, decoded
struct Decoded {
  std::vector<cathlab_rig_RigFrame> frames;
  std::vector<cathlab_rig_DeviceInfo> infos;
  std::vector<cathlab_rig_Pong> pongs;
};
class Host {
 public:
  // decodes everything the device wrote since the last call
  Decoded drain();
  void send(const cathlab_rig_HostCommand& cmd);      // framed, with a leading delimiter once
  void send_bytes(const std::vector<std::uint8_t>& b);
  cathlab::wire::DecoderStats stats() const { return decoder_.stats(); }

 private:
  cathlab::wire::DeviceMessageDecoder decoder_;
  bool sent_delimiter_{false};
};

// command builders
cathlab_rig_HostCommand cmd_start();
cathlab_rig_HostCommand cmd_stop();
cathlab_rig_HostCommand cmd_info();
cathlab_rig_HostCommand cmd_rate(std::uint32_t hz);
cathlab_rig_HostCommand cmd_zero(cathlab_rig_Axis axis);
cathlab_rig_HostCommand cmd_ping(std::uint32_t token);
cathlab_rig_HostCommand cmd_clear();
cathlab_rig_HostCommand cmd_bench(std::int32_t ins, std::int32_t tw, std::uint32_t samples, std::uint32_t inputs = 0);

}  // namespace fake
