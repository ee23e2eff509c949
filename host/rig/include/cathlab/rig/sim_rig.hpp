// sim_rig — the simulated rig as a process-level device: a SimDevice on a pty, driven by a
// clock, a motion source and keyboard-style steps, with fault injection.
//
// Faults act on RigFrames as they leave the device (the wire-level failures of a real link):
//   drop    — the frame is not sent (seq advances: the host sees a gap);
//   corrupt — 1..3 random bits of the encoded frame flipped (the host sees a CRC / COBS error);
//   stall   — no frames for a while (the device keeps sampling, so seq and counts advance);
//   unplug  — the pty is closed (the host's reads hang up) and a new one appears after a delay,
//             optionally with a power cycle (counters and seq restart);
//   garbage — random bytes on the line.
// Output goes through a bounded tx buffer; when the host does not read, whole frames are
// dropped and STATUS_TX_DROPPED is raised, as the firmware's tx ring does.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/pty.hpp"
#include "cathlab/rig/sim_device.hpp"

namespace cathlab::rig {

struct FaultConfig {
  double drop_probability{0.0};
  double corrupt_probability{0.0};
  std::uint64_t seed{1};
};

enum class FrameFate : std::uint8_t { kSent, kDropped, kCorrupted, kStalled, kUnplugged, kTxOverflow };

struct SimRigConfig {
  SimDeviceConfig device;
  FaultConfig faults;
  std::string symlink;       // if set: kept pointing at the current pty (removed while unplugged)
  std::size_t tx_buffer_bytes{16384};
};

struct SimRigStats {
  std::uint64_t frames{0};  // frames the device produced
  std::uint64_t sent{0};
  std::uint64_t dropped{0};
  std::uint64_t corrupted{0};
  std::uint64_t stalled{0};
  std::uint64_t unplugged{0};
  std::uint64_t tx_overflow{0};
  std::uint64_t garbage_bytes{0};
  std::uint64_t commands{0};
  std::uint64_t unplugs{0};
};

class SimRig {
 public:
  explicit SimRig(SimRigConfig cfg = {});  // opens the pty (throws PortError)
  ~SimRig();
  SimRig(const SimRig&) = delete;
  SimRig& operator=(const SimRig&) = delete;

  void start();
  void stop();

  // what a host should open: the symlink if configured, else the current pty ("" while unplugged)
  std::string port_path() const;

  // controls, any thread
  // nullptr: no source, only steps. A source starts when the device first streams.
  void set_motion(std::shared_ptr<MotionSource> m);
  void step(std::int64_t insertion_counts, std::int64_t twist_counts, std::uint32_t samples = 0);
  void set_inputs(std::uint32_t levels);
  void set_faults(const FaultConfig& f);
  void stall(int ms);
  void unplug(int ms, bool power_cycle = true);
  void garbage(std::size_t bytes);
  void reset_device();

  // test hook, called on the rig thread (with the rig's lock held: do not call back into the
  // SimRig from it) for every frame the device produced
  void on_frame(std::function<void(const wire::RigFrame&, FrameFate)> f);

  SimRigStats stats() const;
  bool unplugged() const { return unplugged_.load(); }

 private:
  void run();
  void emit(const wire::DeviceMessage& m, TimeUs now_us);
  void flush_tx();
  void queue_bytes(const std::uint8_t* p, std::size_t n);
  void open_pty();

  SimRigConfig cfg_;
  SimDevice device_;
  std::unique_ptr<Pty> pty_;
  std::unique_ptr<Pty> unplugged_pty_;  // hung up, kept until the replug so its number is not reused
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> unplugged_{false};
  std::vector<std::uint8_t> tx_;
  std::mt19937_64 rng_;

  mutable std::mutex mutex_;  // guards everything below
  std::string current_path_;
  std::shared_ptr<MotionSource> motion_;
  MotionSample last_motion_{};
  bool motion_started_{false};
  TimeUs motion_t0_us_{0};
  std::int64_t step_ins_{0};
  std::int64_t step_tw_{0};
  std::uint32_t step_samples_{0};
  std::uint32_t inputs_{0};
  FaultConfig faults_;
  TimeUs stall_until_us_{0};
  int stall_request_ms_{0};
  int unplug_request_ms_{-1};
  bool unplug_power_cycle_{true};
  TimeUs replug_at_us_{0};
  std::size_t garbage_request_{0};
  bool reset_request_{false};
  std::function<void(const wire::RigFrame&, FrameFate)> on_frame_;
  SimRigStats stats_;
};

}  // namespace cathlab::rig
