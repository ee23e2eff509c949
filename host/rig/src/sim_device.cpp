#include "cathlab/rig/sim_device.hpp"

#include <cstring>
#include <stdexcept>

namespace cathlab::rig {
namespace {

// floor division, for index pulses at multiples of counts_per_rev in either direction
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

std::int32_t wrap32(std::int64_t v) { return static_cast<std::int32_t>(static_cast<std::uint32_t>(v)); }

}  // namespace

void validate(const SimDeviceConfig& c) {
  auto need = [](bool ok, const char* field, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("SimDeviceConfig.") + field + ": " + what);
  };
  need(c.min_rate_hz > 0, "min_rate_hz", "must be > 0");
  need(c.max_rate_hz >= c.min_rate_hz && c.max_rate_hz <= 1000000, "max_rate_hz", "must be in [min_rate_hz, 1e6]");
  need(c.rate_hz >= c.min_rate_hz && c.rate_hz <= c.max_rate_hz, "rate_hz", "must be in [min_rate_hz, max_rate_hz]");
  need(c.insertion_counts_per_rev > 0, "insertion_counts_per_rev", "must be > 0");
  need(c.twist_counts_per_rev > 0, "twist_counts_per_rev", "must be > 0");
  need(c.firmware_version.size() < sizeof(wire::DeviceInfo{}.firmware_version), "firmware_version", "too long");
  need(c.board_id.size() < sizeof(wire::DeviceInfo{}.board_id), "board_id", "too long");
}

SimDevice::SimDevice(SimDeviceConfig cfg) : cfg_(std::move(cfg)), rate_hz_(cfg_.rate_hz) { validate(cfg_); }

wire::DeviceInfo SimDevice::info() const {
  wire::DeviceInfo i = cathlab_rig_DeviceInfo_init_zero;
  i.protocol_version = cfg_.protocol_version;
  std::strncpy(i.firmware_version, cfg_.firmware_version.c_str(), sizeof i.firmware_version - 1);
  std::strncpy(i.board_id, cfg_.board_id.c_str(), sizeof i.board_id - 1);
  i.insertion_counts_per_rev = cfg_.insertion_counts_per_rev;
  i.twist_counts_per_rev = cfg_.twist_counts_per_rev;
  i.sample_rate_hz = rate_hz_;
  i.min_rate_hz = cfg_.min_rate_hz;
  i.max_rate_hz = cfg_.max_rate_hz;
  i.device_uid = cfg_.device_uid;
  i.status = status_;
  i.streaming = streaming_;
  return i;
}

void SimDevice::feed(const std::uint8_t* data, std::size_t n, TimeUs now_us, const EmitFn& emit) {
  for (std::size_t k = 0; k < n; ++k) {
    if (decoder_.push(data[k])) on_command(decoder_.message(), now_us, emit);
  }
  // a malformed command is ignored and flagged (sticky), like the firmware does
  const auto st = decoder_.stats();
  const std::uint32_t rejected = st.frames.crc + st.frames.cobs + st.frames.oversize + st.frames.too_short +
                                 st.protobuf + st.no_body;
  if (rejected != rejected_seen_) {
    rejected_seen_ = rejected;
    status_ |= cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED;
  }
}

void SimDevice::on_command(const wire::HostCommand& cmd, TimeUs now_us, const EmitFn& emit) {
  ++commands_;
  wire::DeviceMessage out = cathlab_rig_DeviceMessage_init_zero;
  switch (cmd.which_body) {
    case cathlab_rig_HostCommand_request_info_tag:
      out.which_body = cathlab_rig_DeviceMessage_info_tag;
      out.body.info = info();
      emit(out);
      return;
    case cathlab_rig_HostCommand_set_rate_tag: {
      const std::uint32_t r = cmd.body.set_rate.rate_hz;
      if (r < cfg_.min_rate_hz || r > cfg_.max_rate_hz) {
        status_ |= cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED;
      } else {
        rate_hz_ = r;
      }
      return;
    }
    case cathlab_rig_HostCommand_zero_tag: {
      const auto axis = cmd.body.zero.axis;
      if (axis == cathlab_rig_Axis_AXIS_INSERTION || axis == cathlab_rig_Axis_AXIS_BOTH) ins_ = 0;
      if (axis == cathlab_rig_Axis_AXIS_TWIST || axis == cathlab_rig_Axis_AXIS_BOTH) tw_ = 0;
      return;
    }
    case cathlab_rig_HostCommand_start_stream_tag: streaming_ = true; return;
    case cathlab_rig_HostCommand_stop_stream_tag: streaming_ = false; return;
    case cathlab_rig_HostCommand_ping_tag:
      out.which_body = cathlab_rig_DeviceMessage_pong_tag;
      out.body.pong.token = cmd.body.ping.token;
      out.body.pong.t_us = now_us;
      emit(out);
      return;
    case cathlab_rig_HostCommand_clear_status_tag: status_ = 0; return;
    case cathlab_rig_HostCommand_bench_motion_tag: {
      if (!cfg_.accepts_bench_motion) {
        status_ |= cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED;
        return;
      }
      const auto& b = cmd.body.bench_motion;
      bench_inputs_ = b.inputs;
      if (b.samples == 0) {
        move(b.insertion_delta_counts, b.twist_delta_counts);
      } else {
        bench_ins_left_ += b.insertion_delta_counts;
        bench_tw_left_ += b.twist_delta_counts;
        bench_samples_left_ = b.samples;
      }
      return;
    }
    default: status_ |= cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED; return;
  }
}

void SimDevice::move(std::int64_t insertion_delta, std::int64_t twist_delta) {
  const auto ipr = static_cast<std::int64_t>(cfg_.insertion_counts_per_rev);
  const auto tpr = static_cast<std::int64_t>(cfg_.twist_counts_per_rev);
  const std::int64_t ins2 = ins_ + insertion_delta;
  const std::int64_t tw2 = tw_ + twist_delta;
  // an index pulse whenever a multiple of counts_per_rev is crossed
  if (floor_div(ins2, ipr) != floor_div(ins_, ipr)) {
    index_events_ |= cathlab_rig_InputBit_INPUT_INSERTION_INDEX;
    ins_index_ = ipr * (insertion_delta > 0 ? floor_div(ins2, ipr) : floor_div(ins_, ipr));
  }
  if (floor_div(tw2, tpr) != floor_div(tw_, tpr)) {
    index_events_ |= cathlab_rig_InputBit_INPUT_TWIST_INDEX;
    tw_index_ = tpr * (twist_delta > 0 ? floor_div(tw2, tpr) : floor_div(tw_, tpr));
  }
  ins_ = ins2;
  tw_ = tw2;
}

void SimDevice::sample(TimeUs now_us, const EmitFn& emit) {
  if (bench_samples_left_ > 0) {
    const std::int64_t di = bench_ins_left_ / bench_samples_left_;
    const std::int64_t dt = bench_tw_left_ / bench_samples_left_;
    bench_ins_left_ -= di;
    bench_tw_left_ -= dt;
    --bench_samples_left_;
    move(di, dt);
  }
  if (!streaming_) return;
  wire::DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
  m.which_body = cathlab_rig_DeviceMessage_frame_tag;
  auto& f = m.body.frame;
  f.seq = seq_++;
  f.t_us = now_us;
  f.insertion_counts = wrap32(ins_);
  f.twist_counts = wrap32(tw_);
  f.inputs = input_levels_ | bench_inputs_ | index_events_;
  f.status = status_;
  f.sample_period_us = period_us();
  f.insertion_index_counts = wrap32(ins_index_);
  f.twist_index_counts = wrap32(tw_index_);
  index_events_ = 0;
  emit(m);
}

void SimDevice::reset(TimeUs now_us, const EmitFn& emit) {
  (void)now_us;
  rate_hz_ = cfg_.rate_hz;
  streaming_ = false;
  seq_ = 0;
  ins_ = tw_ = 0;
  ins_index_ = tw_index_ = 0;
  index_events_ = 0;
  input_levels_ = 0;
  bench_inputs_ = 0;
  status_ = 0;
  bench_ins_left_ = bench_tw_left_ = 0;
  bench_samples_left_ = 0;
  decoder_.resync();
  wire::DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
  m.which_body = cathlab_rig_DeviceMessage_info_tag;
  m.body.info = info();
  emit(m);
}

}  // namespace cathlab::rig
