// sim_rig — the simulated rig as a process-level device: the firmware's own App on a simulated
// board (cathlab_fw_sim, firmware/boards/host_sim) on a pty, driven by a clock, a motion source
// and keyboard-style steps, with fault injection. There is one device core: what the box does
// on the wire (commands, seq, status, index, debounce, rates, DeviceInfo) is the firmware's code.
//
// Faults act on RigFrames as they leave the device (the wire-level failures of a real link):
//   drop    — the frame is not sent (seq advances: the host sees a gap);
//   corrupt — 1..3 random bits of the encoded frame flipped (the host sees a CRC / COBS error);
//   stall   — no frames for a while (the device keeps sampling, so seq and counts advance);
//   unplug  — the pty is closed (the host's reads hang up) and a new one appears after a delay,
//             optionally with a power cycle (counters and seq restart);
//   garbage — random bytes on the line.
// Output goes through a bounded tx buffer, which is the board's tx ring: when the host does not
// read, the firmware drops whole frames and raises STATUS_TX_DROPPED itself. Every tick is fired
// at its own device time and followed by a main-loop pass: a rig thread the OS descheduled is a
// paused MCU (interrupt and main loop alike), which catches up with a burst of frames rather
// than a sample overrun the MCU would not have had.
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
#include "cathlab/rig/worker.hpp"
#include "cathlab/units.hpp"
#include "cathlab/wire/codec.hpp"
#include "cathlab/wire/protocol_version.hpp"

namespace cathlab::fw::sim {
class SimBoard;
}

namespace cathlab::rig {

// the simulated box (what its firmware reports is the firmware's; these are the board's facts)
struct SimDeviceConfig {
  // DeviceInfo.protocol_version as the host sees it: another value rewrites the DeviceInfo
  // messages on the wire (a device of another protocol, for the host's version check)
  std::uint32_t protocol_version{wire::kProtocolVersion};
  std::string board_id{"cathlab-sim"};
  std::uint32_t insertion_counts_per_rev{4096};
  std::uint32_t twist_counts_per_rev{4096};
  // the box's mechanics as its DeviceInfo reports them (0 = not reported, as old firmware)
  std::uint32_t insertion_wheel_diameter_um{20000};
  std::uint32_t twist_sleeve_teeth{40};
  std::uint32_t twist_encoder_teeth{40};
  // rate at power-on: the firmware boots at 1 kHz; another rate is set as if a host had sent
  // set_rate before connecting (the firmware's range, 100..4000 Hz)
  std::uint32_t rate_hz{1000};
  std::uint32_t device_uid{0x5100cafe};
  // a bench board: the encoders follow HostCommand.bench_motion (the qemu board's source), not
  // the motion source and steps
  bool bench_encoder{false};
};
// throws std::invalid_argument naming the field
void validate(const SimDeviceConfig& c);
// the DeviceInfo the simulated box's firmware sends at power-on (so a tool can compute the
// nominal scales of the box it is about to simulate)
wire::DeviceInfo device_info(const SimDeviceConfig& c);

// the simulated box's firmware with no clock, pty or faults: host bytes in, device bytes out
// (for tools that drive the wire themselves, e.g. the soak answering the handshake)
class SimFirmware {
 public:
  explicit SimFirmware(const SimDeviceConfig& cfg = {});  // powers on (boot output pending)
  ~SimFirmware();
  SimFirmware(const SimFirmware&) = delete;
  SimFirmware& operator=(const SimFirmware&) = delete;
  // host bytes in, one main-loop pass at now_us; returns everything written since the last call
  std::vector<std::uint8_t> feed(const std::uint8_t* data, std::size_t n, TimeUs now_us);
  bool streaming() const;
  std::uint64_t commands() const;

 private:
  std::unique_ptr<fw::sim::SimBoard> board_;
  std::vector<std::uint8_t> out_;
};

struct FaultConfig {
  double drop_probability{0.0};
  double corrupt_probability{0.0};
  std::uint64_t seed{1};
};

// kTxOverflow and kSampleOverrun are frames the firmware itself did not send (a seq it skipped:
// tx ring full, or a tick the main loop could not take); on_frame then carries only the seq
enum class FrameFate : std::uint8_t { kSent, kDropped, kCorrupted, kStalled, kUnplugged, kTxOverflow, kSampleOverrun };

struct SimRigConfig {
  SimDeviceConfig device;
  FaultConfig faults;
  std::string symlink;       // if set: kept pointing at the current pty (removed while unplugged);
                             // must not exist or be a stale link (check_link_replaceable)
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
  std::uint64_t sample_overrun{0};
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
  void boot(TimeUs now_us);
  std::size_t tx_free() const;
  void on_tx(const std::uint8_t* p, std::size_t n);
  void frame_out(const wire::RigFrame& f, std::uint8_t* buf, std::size_t n);
  void report_skipped(std::uint32_t upto);
  void report(const wire::RigFrame& f, FrameFate fate);
  void flush_tx();
  void queue_bytes(const std::uint8_t* p, std::size_t n);
  void open_pty();

  SimRigConfig cfg_;
  std::unique_ptr<fw::sim::SimBoard> board_;  // the firmware (rig thread, under mutex_)
  wire::DeviceMessageDecoder tx_decoder_;      // what the firmware wrote, per write
  TimeUs now_us_{0};
  std::uint32_t expected_seq_{0};              // next seq the firmware has not yet accounted for
  std::uint32_t tx_dropped_seen_{0};
  std::uint64_t commands_before_{0};           // commands of earlier power cycles
  std::unique_ptr<Pty> pty_;
  std::unique_ptr<Pty> unplugged_pty_;  // hung up, kept until the replug so its number is not reused
  Worker worker_;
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
