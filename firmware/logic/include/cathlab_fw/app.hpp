// app — the firmware's thin driver: sampling tick (interrupt) and main-loop poll.
//
// Two contexts, one lock-free queue between them (spsc.hpp):
//   on_tick()  sampling-timer interrupt, highest priority: latches the raw encoder counters,
//              index latches and pedal levels of this instant into a Snapshot (a few dozen
//              cycles, so the sampling instant jitters by the interrupt latency only);
//   poll()     main loop: host commands (command.cpp), then for each snapshot in order the
//              wrap-safe accumulation (counter.hpp), debounce (debounce.hpp), sticky status
//              (status.hpp) and, while streaming, one RigFrame (frame.cpp); then the watchdog.
// A tick whose snapshot does not fit the queue is still numbered, so the main loop sees the
// hole, flags STATUS_SAMPLE_OVERRUN and advances seq: the host sees a gap, never a lie.
// Nothing here allocates or throws; the App is one static object on the board.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "cathlab/wire/codec.hpp"
#include "cathlab_fw/bench_encoder.hpp"
#include "cathlab_fw/board.h"
#include "cathlab_fw/counter.hpp"
#include "cathlab_fw/debounce.hpp"
#include "cathlab_fw/spsc.hpp"
#include "cathlab_fw/status.hpp"
#include "cathlab_fw/watchdog.hpp"

#ifndef CATHLAB_FW_VERSION
#define CATHLAB_FW_VERSION "0.0.0"
#endif

namespace cathlab::fw {

constexpr std::uint32_t kMinRateHz = 100;
constexpr std::uint32_t kMaxRateHz = 4000;
constexpr std::uint32_t kDefaultRateHz = 1000;

// sample period [us] of a rate [Hz], rounded to the microsecond
constexpr std::uint32_t period_of_rate(std::uint32_t rate_hz) { return (1000000u + rate_hz / 2u) / rate_hz; }

// what the tick interrupt hands to the main loop
struct Snapshot {
  std::uint32_t tick{0};              // running tick number (wraps)
  std::uint64_t t_us{0};              // device time of the tick [us]
  std::uint32_t period_us{0};         // period that ended at this tick [us]
  std::uint32_t raw[kAxes]{};         // hardware counters
  std::uint32_t index_raw[kAxes]{};   // counter latched at an index pulse (if index_mask bit)
  std::uint32_t inputs_raw{0};        // pedal levels before debounce
  std::uint8_t index_mask{0};         // bit a: index pulse on axis a since the last tick
  bool streaming{false};              // stream was on at this tick
};

class App {
 public:
  static constexpr std::uint32_t kSnapshotQueue = 8;  // 2 ms of slack at 4 kHz

  // reads the board description, starts the sampling timer, announces DeviceInfo
  void init();
  // sampling-timer interrupt
  void on_tick(std::uint64_t t_us, std::uint32_t period_us);
  // main loop body: returns after handling what was pending
  void poll();
  // nothing queued for the main loop (the board may sleep until the next interrupt)
  bool idle() const { return snapshots_.empty(); }

  // observers (tests, diagnostics)
  const StatusFlags& status() const { return status_; }
  bool streaming() const { return streaming_.load(std::memory_order_relaxed); }
  std::uint32_t rate_hz() const { return rate_hz_; }
  std::int32_t counts(Axis a) const { return counter_[a].counts(); }
  std::uint32_t seq() const { return seq_; }
  std::uint32_t commands_ok() const { return commands_ok_; }
  std::uint32_t commands_rejected() const { return status_.count(Fault::kCommandRejected); }
  std::uint32_t ticks_processed() const { return ticks_processed_; }
  std::uint32_t watchdog_feeds() const { return watchdog_.feeds(); }

 private:
  // command.cpp
  void handle_rx();
  void handle_command(const wire::HostCommand& cmd);
  void reject() { status_.raise(Fault::kCommandRejected); }
  // frame.cpp
  void process(const Snapshot& s);
  void send_frame(const Snapshot& s);
  void send_info();
  void send_pong(std::uint32_t token);
  bool send(const wire::DeviceMessage& msg, bool lead_delimiter = false);

  const BoardInfo* board_{nullptr};
  BenchEncoder bench_;
  Spsc<Snapshot, kSnapshotQueue> snapshots_;
  std::atomic<bool> streaming_{false};
  std::uint32_t tick_isr_{0};          // written by the interrupt only

  wire::HostCommandDecoder decoder_;
  std::uint32_t decoder_errors_seen_{0};
  std::uint32_t commands_ok_{0};

  CounterExtender counter_[kAxes];
  std::int32_t index_counts_[kAxes]{};
  std::uint32_t index_pending_{0};     // InputBit index flags for the next frame
  Debouncer debounce_;
  StatusFlags status_;
  WatchdogKeeper watchdog_;
  std::uint32_t rate_hz_{kDefaultRateHz};
  std::uint32_t next_tick_{0};         // tick number the main loop expects next
  bool have_tick_{false};
  std::uint32_t ticks_processed_{0};
  std::uint32_t seq_{0};               // seq of the next frame
  bool lead_pending_{true};            // nothing sent since boot: the next write opens with 0x00
};

}  // namespace cathlab::fw
