// spsc_queue — bounded lock-free single-producer / single-consumer ring.
//
// The link's reader thread is the producer, the simulation loop the consumer. Capacity is
// rounded up to a power of two; head and tail sit on their own cache lines, and each side
// keeps a cached copy of the other's index so that a push or pop touches the shared line only
// when the cached view says full / empty. push() never blocks: when full it returns false and
// the producer decides (the link counts an overflow and drops the sample).
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>

namespace cathlab::rig {

template <class T>
class SpscQueue {
 public:
  explicit SpscQueue(std::size_t min_capacity) {
    std::size_t c = 2;
    while (c < min_capacity) c <<= 1;
    mask_ = c - 1;
    slots_ = std::make_unique<T[]>(c);
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const { return mask_ + 1; }

  // producer side
  bool push(const T& v) {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t - head_cache_ > mask_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (t - head_cache_ > mask_) return false;
    }
    slots_[t & mask_] = v;
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

  // consumer side
  bool pop(T& out) {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (h == tail_cache_) return false;
    }
    out = slots_[h & mask_];
    head_.store(h + 1, std::memory_order_release);
    return true;
  }

  // approximate, for statistics
  std::size_t size() const {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }

 private:
  static constexpr std::size_t kLine = 64;
  std::unique_ptr<T[]> slots_;
  std::size_t mask_{0};
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the consumer
  std::size_t tail_cache_{0};                         // consumer's view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the producer
  std::size_t head_cache_{0};                         // producer's view of head_
};

}  // namespace cathlab::rig
