// latest — a lock-free triple buffer: one writer publishes whole values, one reader takes the
// newest. Neither side ever waits for the other (the solver never waits for the screen, the
// screen never blocks on the solver); a slow reader just skips values.
#pragma once

#include <atomic>
#include <cstdint>

namespace cathlab::session {

template <class T>
class Latest {
 public:
  // writer: fill back(), then publish()
  T& back() { return slot_[back_]; }
  void publish() {
    const std::uint32_t prev = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
    back_ = prev & kIndex;
  }
  // reader: true if a newer value was taken into front()
  bool take() {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint32_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndex;
    return true;
  }
  const T& front() const { return slot_[front_]; }
  T& slot(int i) { return slot_[i]; }  // setup only (sizing), before any thread runs

 private:
  static constexpr std::uint32_t kFresh = 4, kIndex = 3;
  T slot_[3];
  std::uint32_t back_ = 0, front_ = 1;
  std::atomic<std::uint32_t> middle_{2};
};

}  // namespace cathlab::session
