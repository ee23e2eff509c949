// sequence — tracks RigFrame.seq across the stream: lost frames, duplicates, device restarts.
// Wrap-safe: seq is a 32-bit counter and the difference is taken modulo 2^32.
#pragma once

#include <cstdint>

namespace cathlab::wire {

enum class SeqEvent : std::uint8_t {
  kFirst,      // first frame seen
  kInOrder,    // seq == last + 1
  kGap,        // frames lost: gap() tells how many
  kDuplicate,  // seq == last
  kBackward,   // seq went back (device restart or reordering); tracking restarts from it
};

class SeqTracker {
 public:
  SeqEvent on_frame(std::uint32_t seq) {
    ++received_;
    if (!have_) {
      have_ = true;
      last_ = seq;
      gap_ = 0;
      return SeqEvent::kFirst;
    }
    const std::uint32_t d = seq - last_;
    gap_ = 0;
    if (d == 1) {
      last_ = seq;
      return SeqEvent::kInOrder;
    }
    if (d == 0) {
      ++duplicates_;
      return SeqEvent::kDuplicate;
    }
    if (d < 0x80000000u) {
      gap_ = d - 1;
      lost_ += gap_;
      ++gaps_;
      last_ = seq;
      return SeqEvent::kGap;
    }
    ++backward_;
    last_ = seq;
    return SeqEvent::kBackward;
  }
  void reset() { *this = SeqTracker{}; }

  std::uint32_t gap() const { return gap_; }  // frames lost before the last one
  std::uint64_t received() const { return received_; }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t gaps() const { return gaps_; }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t backward() const { return backward_; }
  std::uint32_t last() const { return last_; }

 private:
  bool have_{false};
  std::uint32_t last_{0};
  std::uint32_t gap_{0};
  std::uint64_t received_{0};
  std::uint64_t lost_{0};
  std::uint64_t gaps_{0};
  std::uint64_t duplicates_{0};
  std::uint64_t backward_{0};
};

}  // namespace cathlab::wire
