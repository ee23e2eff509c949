// worker — one background thread and the flag that keeps it going: the link's reader and the
// simulated rig's clock both run a loop while running() and are stopped by joining it.
#pragma once

#include <atomic>
#include <thread>
#include <utility>

namespace cathlab::rig {

class Worker {
 public:
  Worker() = default;
  ~Worker() { stop(); }
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;

  // starts body on the thread unless it runs already
  template <class Body>
  void start(Body&& body) {
    if (running_.exchange(true)) return;
    thread_ = std::thread(std::forward<Body>(body));
  }
  // asks the loop to end and waits for it
  void stop() {
    running_.store(false);
    if (thread_.joinable()) thread_.join();
  }
  bool running() const { return running_.load(); }

 private:
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace cathlab::rig
