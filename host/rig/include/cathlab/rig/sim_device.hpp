// sim_device — the device core of the simulated rig: what the box's firmware does on the wire,
// in a few hundred lines, so the host can be developed and tested without hardware.
//
// It answers HostCommands (request_info, set_rate, zero, start/stop_stream, ping,
// clear_status, bench_motion), keeps the encoder counters (wrapping int32), the sequence
// number and the sticky status bits, and emits one RigFrame per sample tick while streaming.
// Time is given by the caller (no clock, no I/O), so it is deterministic; SimRig (sim_rig.hpp)
// puts it on a pty with a clock and fault injection. Kept small and separate on purpose: the
// firmware's portable logic may replace it later.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "cathlab/units.hpp"
#include "cathlab/wire/codec.hpp"

namespace cathlab::rig {

struct SimDeviceConfig {
  std::uint32_t protocol_version{cathlab_rig_Protocol_PROTOCOL_VERSION};
  std::string firmware_version{"sim-0.1.0"};
  std::string board_id{"cathlab-sim"};
  std::uint32_t insertion_counts_per_rev{4096};
  std::uint32_t twist_counts_per_rev{4096};
  std::uint32_t rate_hz{1000};
  std::uint32_t min_rate_hz{10};
  std::uint32_t max_rate_hz{4000};
  std::uint32_t device_uid{0x5100cafe};
  bool accepts_bench_motion{true};  // a bench board; real boards reject bench_motion
};
// throws std::invalid_argument naming the field
void validate(const SimDeviceConfig& c);

using EmitFn = std::function<void(const wire::DeviceMessage&)>;

class SimDevice {
 public:
  explicit SimDevice(SimDeviceConfig cfg = {});

  // bytes from the host; replies go to emit
  void feed(const std::uint8_t* data, std::size_t n, TimeUs now_us, const EmitFn& emit);
  void on_command(const wire::HostCommand& cmd, TimeUs now_us, const EmitFn& emit);

  // one sample tick: applies pending bench motion, latches index pulses, emits a frame if streaming
  void sample(TimeUs now_us, const EmitFn& emit);

  // the emulated encoders (absolute counts of the source; the device counts from its last zero)
  void move(std::int64_t insertion_delta, std::int64_t twist_delta);
  void set_inputs(std::uint32_t levels) { input_levels_ = levels; }
  void raise_status(std::uint32_t bits) { status_ |= bits; }
  // power cycle: counters, seq and status cleared, streaming off, DeviceInfo sent (as on start)
  void reset(TimeUs now_us, const EmitFn& emit);

  bool streaming() const { return streaming_; }
  std::uint32_t rate_hz() const { return rate_hz_; }
  std::uint32_t period_us() const { return 1000000u / rate_hz_; }
  std::uint32_t next_seq() const { return seq_; }
  Counts insertion() const { return Counts(static_cast<std::int32_t>(static_cast<std::uint32_t>(ins_))); }
  Counts twist() const { return Counts(static_cast<std::int32_t>(static_cast<std::uint32_t>(tw_))); }
  std::uint32_t status() const { return status_; }
  wire::DeviceInfo info() const;
  const SimDeviceConfig& config() const { return cfg_; }
  std::uint64_t commands() const { return commands_; }

 private:
  SimDeviceConfig cfg_;
  wire::HostCommandDecoder decoder_;
  std::uint32_t rejected_seen_{0};
  std::uint32_t rate_hz_;
  bool streaming_{false};
  std::uint32_t seq_{0};
  std::int64_t ins_{0};  // counts since the last zero (reported mod 2^32)
  std::int64_t tw_{0};
  std::int64_t ins_index_{0};  // counts at the last index pulse
  std::int64_t tw_index_{0};
  std::uint32_t index_events_{0};
  std::uint32_t input_levels_{0};
  std::uint32_t bench_inputs_{0};  // pedal levels presented by bench_motion
  std::uint32_t status_{0};
  std::int64_t bench_ins_left_{0};
  std::int64_t bench_tw_left_{0};
  std::uint32_t bench_samples_left_{0};
  std::uint64_t commands_{0};
};

}  // namespace cathlab::rig
