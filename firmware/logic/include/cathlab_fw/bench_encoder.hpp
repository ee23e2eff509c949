// bench_encoder — the encoder source of bench boards (qemu netduino2), driven by the host.
//
// qemu emulates neither timer encoder mode nor GPIO inputs, so a bench board moves a virtual
// encoder along segments the host sends (HostCommand.bench_motion): each segment moves both axes
// by its deltas spread linearly over `samples` ticks, position after k of S ticks being
// start + trunc(delta * k / S), and presents its `inputs` on the pedals from its first tick.
// Segments run back to back from a FIFO, and only while the stream runs, so frame n of a stream
// shows the trajectory after n+1 ticks — a test can check every count exactly.
// The source imitates a 16-bit hardware counter (raw = position mod 2^16), so the firmware's wrap
// extension is exercised under qemu, and fires an index pulse whenever the position steps onto a
// multiple of counts_per_rev, latching that position like the EXTI handler of a real board.
#pragma once

#include <cstdint>

#include "cathlab_fw/board.h"
#include "cathlab_fw/spsc.hpp"

namespace cathlab::fw {

struct BenchSegment {
  std::int32_t delta[kAxes]{};  // [counts]
  std::uint32_t samples{0};     // ticks to spread the motion over (0 = all on the next tick)
  std::uint32_t inputs{0};      // pedal levels (InputBit) while the segment runs
};

class BenchEncoder {
 public:
  static constexpr std::uint8_t kCounterBits = 16;
  static constexpr std::uint32_t kQueue = 16;

  void set_counts_per_rev(const std::uint32_t cpr[kAxes]) {
    for (int a = 0; a < kAxes; ++a) cpr_[a] = cpr[a];
  }
  // main loop: queue a segment; false if the FIFO is full
  bool push(const BenchSegment& s) { return queue_.push(s); }

  // tick handler: one tick of motion
  void advance();

  std::uint32_t raw(Axis a) const { return static_cast<std::uint32_t>(pos_[a]) & 0xFFFFu; }
  std::int32_t position(Axis a) const { return pos_[a]; }
  std::uint32_t inputs() const { return inputs_; }
  // index pulse since the last take, and the raw counter latched at it
  bool take_index(Axis a, std::uint32_t* raw_at_index);
  bool busy() const { return active_ || !queue_.empty(); }

 private:
  void step_axis(int a, std::int32_t to);
  Spsc<BenchSegment, kQueue> queue_;
  BenchSegment seg_{};
  bool active_{false};
  std::uint32_t k_{0};            // ticks done in the current segment
  std::int32_t start_[kAxes]{};   // position at the segment's start
  std::int32_t pos_[kAxes]{};     // [counts]
  std::uint32_t cpr_[kAxes]{0, 0};
  bool index_[kAxes]{};
  std::uint32_t index_raw_[kAxes]{};
  std::uint32_t inputs_{0};
};

}  // namespace cathlab::fw
