// helpers shared by the rig tests: waiting with a deadline, a link on a simulated rig.
#pragma once

#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/sim_rig.hpp"

namespace cathlab::rig::test {

// polls pred every ms until it holds or timeout_ms passed (deadlines, not timing asserts)
inline bool wait_until(const std::function<bool()>& pred, int timeout_ms = 5000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return pred();
}

// an opener that follows the simulated rig's current pty (none while it is unplugged)
inline PortOpener sim_opener(const SimRig& sim) {
  return [&sim]() -> std::unique_ptr<BytePort> {
    const std::string p = sim.port_path();
    if (p.empty()) throw PortError("simulated rig unplugged");
    return std::make_unique<PosixPort>(p);
  };
}

// a started simulated rig and a started link to it (stopped in reverse order)
struct SimLink {
  explicit SimLink(SimRigConfig sc = {}, LinkConfig lc = {})
      : sim(std::move(sc)), link((lc.open = sim_opener(sim), std::move(lc))) {
    sim.start();
    link.start();
  }
  ~SimLink() {
    link.stop();
    sim.stop();
  }
  SimRig sim;
  Link link;
};

// the DeviceInfo of a box like the qemu target: 2000 counts/rev on a 20 mm wheel, 40:40 pulleys
inline wire::DeviceInfo qemu_like_info() {
  wire::DeviceInfo info = cathlab_rig_DeviceInfo_init_zero;
  std::snprintf(info.board_id, sizeof info.board_id, "qemu-netduino2");
  std::snprintf(info.firmware_version, sizeof info.firmware_version, "0.1.0");
  info.protocol_version = 1;
  info.device_uid = 0x0badf00d;
  info.insertion_counts_per_rev = 2000;
  info.twist_counts_per_rev = 4096;
  info.insertion_wheel_diameter_um = 20000;
  info.twist_sleeve_teeth = 40;
  info.twist_encoder_teeth = 40;
  info.sample_rate_hz = 1000;
  return info;
}

// ground truth of every frame the simulated rig produced, by seq
class Truth {
 public:
  struct Entry {
    Counts insertion;
    Counts twist;
    FrameFate fate;
  };
  void attach(SimRig& sim) {
    sim.on_frame([this](const wire::RigFrame& f, FrameFate fate) {
      std::lock_guard<std::mutex> lock(m_);
      by_seq_[f.seq] = Entry{Counts(f.insertion_counts), Counts(f.twist_counts), fate};
    });
  }
  // true if the sample carries exactly what the device sent under that seq
  bool matches(const RigSample& s) const {
    std::lock_guard<std::mutex> lock(m_);
    const auto it = by_seq_.find(s.seq);
    return it != by_seq_.end() && it->second.insertion == s.insertion && it->second.twist == s.twist;
  }
  std::map<std::uint32_t, Entry> snapshot() const {
    std::lock_guard<std::mutex> lock(m_);
    return by_seq_;
  }

 private:
  mutable std::mutex m_;
  std::map<std::uint32_t, Entry> by_seq_;
};

}  // namespace cathlab::rig::test
