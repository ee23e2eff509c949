// spsc — single-producer single-consumer ring between one interrupt and the main loop.
//
// Lock-free: the producer writes the slot, then publishes head; the consumer reads the slot,
// then publishes tail. 32-bit aligned loads and stores are atomic on Cortex-M3/M4, and
// std::atomic with acquire/release keeps the compiler (and the host's CPU) from reordering the
// slot access across the index update. No interrupt masking, so the sampling interrupt never
// waits for the main loop (sample jitter stays at the interrupt latency).
#pragma once

#include <atomic>
#include <cstdint>

namespace cathlab::fw {

template <class T, std::uint32_t N>
class Spsc {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");

 public:
  // producer side; false if full
  bool push(const T& v) {
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= N) return false;
    slots_[h & (N - 1)] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  // consumer side; false if empty
  bool pop(T& out) {
    const std::uint32_t t = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == t) return false;
    out = slots_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }
  bool empty() const { return head_.load(std::memory_order_acquire) == tail_.load(std::memory_order_acquire); }
  std::uint32_t size() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  static constexpr std::uint32_t capacity() { return N; }

 private:
  T slots_[N]{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

}  // namespace cathlab::fw
