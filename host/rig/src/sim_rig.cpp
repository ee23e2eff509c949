#include "cathlab/rig/sim_rig.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>

#include "cathlab/rig/bit_flips.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab_fw/sim_board.hpp"

namespace cathlab::rig {
namespace {

std::int64_t steady_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

constexpr int kBurst = 8;  // ticks between uart drains while catching up

fw::sim::SimBoardConfig board_config(const SimDeviceConfig& c) {
  fw::sim::SimBoardConfig b;
  b.board_id = c.board_id;
  b.counts_per_rev[fw::kInsertion] = c.insertion_counts_per_rev;
  b.counts_per_rev[fw::kTwist] = c.twist_counts_per_rev;
  b.device_uid = c.device_uid;
  b.insertion_wheel_diameter_um = c.insertion_wheel_diameter_um;
  b.twist_sleeve_teeth = c.twist_sleeve_teeth;
  b.twist_encoder_teeth = c.twist_encoder_teeth;
  b.bench_encoder = c.bench_encoder;
  return b;
}

}  // namespace

void validate(const SimDeviceConfig& c) {
  if (c.rate_hz < fw::kMinRateHz || c.rate_hz > fw::kMaxRateHz)
    throw std::invalid_argument("SimDeviceConfig.rate_hz: must be in [" + std::to_string(fw::kMinRateHz) + ", " +
                                std::to_string(fw::kMaxRateHz) + "] Hz (the firmware's range)");
  try {
    fw::sim::validate(board_config(c));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("SimDeviceConfig: ") + e.what());
  }
}

SimFirmware::SimFirmware(const SimDeviceConfig& cfg) {
  validate(cfg);
  board_ = std::make_unique<fw::sim::SimBoard>(
      board_config(cfg), [] { return std::size_t{1} << 20; },
      [this](const std::uint8_t* p, std::size_t n) { out_.insert(out_.end(), p, p + n); });
  board_->power_on(0);
}

SimFirmware::~SimFirmware() = default;

wire::DeviceInfo device_info(const SimDeviceConfig& c) {
  SimFirmware fw(c);
  const std::vector<std::uint8_t> boot = fw.feed(nullptr, 0, 0);
  wire::DeviceMessageDecoder d;
  d.push(wire::kDelimiter);
  for (const std::uint8_t b : boot) {
    if (d.push(b) && d.message().which_body == cathlab_rig_DeviceMessage_info_tag) {
      wire::DeviceInfo info = d.message().body.info;
      info.protocol_version = c.protocol_version;  // as SimRig rewrites it on the wire
      return info;
    }
  }
  throw std::logic_error("simulated firmware sent no DeviceInfo at power-on");
}

std::vector<std::uint8_t> SimFirmware::feed(const std::uint8_t* data, std::size_t n, TimeUs now_us) {
  board_->receive(data, n);
  board_->poll(now_us);
  std::vector<std::uint8_t> out;
  out.swap(out_);
  return out;
}

bool SimFirmware::streaming() const { return board_->app().streaming(); }
std::uint64_t SimFirmware::commands() const {
  return std::uint64_t{board_->app().commands_ok()} + board_->app().commands_rejected();
}

SimRig::SimRig(SimRigConfig cfg) : cfg_(std::move(cfg)), rng_(cfg_.faults.seed) {
  validate(cfg_.device);
  faults_ = cfg_.faults;
  if (!cfg_.symlink.empty()) check_link_replaceable(cfg_.symlink);
  open_pty();
  board_ = std::make_unique<fw::sim::SimBoard>(
      board_config(cfg_.device), [this] { return tx_free(); }, [this](const std::uint8_t* p, std::size_t n) { on_tx(p, n); });
  std::lock_guard<std::mutex> lock(mutex_);
  boot(0);
}

// power-on of the box (mutex_ held)
void SimRig::boot(TimeUs now_us) {
  if (board_->app_running()) commands_before_ += board_->app().commands_ok() + board_->app().commands_rejected();
  now_us_ = now_us;
  expected_seq_ = 0;
  tx_dropped_seen_ = 0;
  tx_decoder_.resync();
  board_->power_on(now_us);
  if (cfg_.device.rate_hz != fw::kDefaultRateHz) {
    // the configured rate, as a host would have set it
    wire::HostCommand c = cathlab_rig_HostCommand_init_zero;
    c.which_body = cathlab_rig_HostCommand_set_rate_tag;
    c.body.set_rate.rate_hz = cfg_.device.rate_hz;
    std::uint8_t buf[1 + wire::kMaxHostFrameBytes];
    buf[0] = wire::kDelimiter;
    const std::size_t n = wire::encode_host_command(c, buf + 1, sizeof buf - 1);
    board_->receive(buf, 1 + n);
    board_->poll(now_us);
  }
}

SimRig::~SimRig() {
  stop();
  if (!cfg_.symlink.empty()) ::unlink(cfg_.symlink.c_str());
}

void SimRig::open_pty() {
  pty_ = std::make_unique<Pty>();
  if (!cfg_.symlink.empty()) update_symlink(cfg_.symlink, pty_->slave_path());
  std::lock_guard<std::mutex> lock(mutex_);
  current_path_ = pty_->slave_path();
}

void SimRig::start() {
  worker_.start([this] { run(); });
}

void SimRig::stop() {
  worker_.stop();
}

std::string SimRig::port_path() const {
  if (!cfg_.symlink.empty()) return cfg_.symlink;
  std::lock_guard<std::mutex> lock(mutex_);
  return current_path_;
}

void SimRig::set_motion(std::shared_ptr<MotionSource> m) {
  std::lock_guard<std::mutex> lock(mutex_);
  motion_ = std::move(m);
  motion_started_ = false;
}

void SimRig::step(std::int64_t insertion_counts, std::int64_t twist_counts, std::uint32_t samples) {
  std::lock_guard<std::mutex> lock(mutex_);
  step_ins_ += insertion_counts;
  step_tw_ += twist_counts;
  step_samples_ = std::max<std::uint32_t>(samples, 1);
}

void SimRig::set_inputs(std::uint32_t levels) {
  std::lock_guard<std::mutex> lock(mutex_);
  inputs_ = levels;
}

void SimRig::set_faults(const FaultConfig& f) {
  std::lock_guard<std::mutex> lock(mutex_);
  faults_ = f;
}

void SimRig::stall(int ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  stall_request_ms_ = ms;
}

void SimRig::unplug(int ms, bool power_cycle) {
  std::lock_guard<std::mutex> lock(mutex_);
  unplug_request_ms_ = ms;
  unplug_power_cycle_ = power_cycle;
}

void SimRig::garbage(std::size_t bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  garbage_request_ += bytes;
}

void SimRig::reset_device() {
  std::lock_guard<std::mutex> lock(mutex_);
  reset_request_ = true;
}

void SimRig::on_frame(std::function<void(const wire::RigFrame&, FrameFate)> f) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_frame_ = std::move(f);
}

SimRigStats SimRig::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  SimRigStats s = stats_;
  s.commands = commands_before_ + board_->app().commands_ok() + board_->app().commands_rejected();
  return s;
}

void SimRig::queue_bytes(const std::uint8_t* p, std::size_t n) { tx_.insert(tx_.end(), p, p + n); }

void SimRig::flush_tx() {
  if (!pty_ || tx_.empty()) return;
  const ssize_t w = ::write(pty_->master_fd(), tx_.data(), tx_.size());
  if (w > 0) tx_.erase(tx_.begin(), tx_.begin() + w);
}

// the board's tx ring (mutex_ held, called from inside the firmware): unplugged, the uart
// sends into the void
std::size_t SimRig::tx_free() const {
  if (!pty_) return std::size_t{1} << 20;
  return tx_.size() >= cfg_.tx_buffer_bytes ? 0 : cfg_.tx_buffer_bytes - tx_.size();
}

// every write of the firmware is one whole message (or the boot delimiter): decode it to know
// what it is, then frames go through the fault injection and the rest to the line
void SimRig::on_tx(const std::uint8_t* p, std::size_t n) {
  const wire::DeviceMessage* msg = nullptr;
  tx_decoder_.push(wire::kDelimiter);
  for (std::size_t k = 0; k < n; ++k) {
    if (tx_decoder_.push(p[k])) msg = &tx_decoder_.message();
  }
  if (msg != nullptr && msg->which_body == cathlab_rig_DeviceMessage_frame_tag) {
    std::vector<std::uint8_t> buf(p, p + n);
    frame_out(msg->body.frame, buf.data(), buf.size());
    return;
  }
  if (!pty_) return;
  if (msg != nullptr && msg->which_body == cathlab_rig_DeviceMessage_info_tag &&
      cfg_.device.protocol_version != msg->body.info.protocol_version) {
    // a device of another protocol version, as far as the host can tell
    wire::DeviceMessage m = *msg;
    m.body.info.protocol_version = cfg_.device.protocol_version;
    std::uint8_t buf[1 + wire::kMaxDeviceFrameBytes];
    buf[0] = wire::kDelimiter;
    const std::size_t k = wire::encode_device_message(m, buf + 1, sizeof buf - 1);
    queue_bytes(buf, 1 + k);
    return;
  }
  queue_bytes(p, n);
}

void SimRig::report(const wire::RigFrame& f, FrameFate fate) {
  ++stats_.frames;
  switch (fate) {
    case FrameFate::kSent: ++stats_.sent; break;
    case FrameFate::kDropped: ++stats_.dropped; break;
    case FrameFate::kCorrupted: ++stats_.corrupted; break;
    case FrameFate::kStalled: ++stats_.stalled; break;
    case FrameFate::kUnplugged: ++stats_.unplugged; break;
    case FrameFate::kTxOverflow: ++stats_.tx_overflow; break;
    case FrameFate::kSampleOverrun: ++stats_.sample_overrun; break;
  }
  if (on_frame_) on_frame_(f, fate);
}

// seqs the firmware skipped without writing a frame: a full tx ring (it counts those) or ticks
// its snapshot queue could not take
void SimRig::report_skipped(std::uint32_t upto) {
  if (!board_->app_running()) return;
  const std::uint32_t tx_dropped = board_->app().status().count(fw::Fault::kTxDropped);
  const bool overflow = tx_dropped != tx_dropped_seen_;
  tx_dropped_seen_ = tx_dropped;
  for (; static_cast<std::int32_t>(upto - expected_seq_) > 0; ++expected_seq_) {
    wire::RigFrame f = cathlab_rig_RigFrame_init_zero;
    f.seq = expected_seq_;
    report(f, overflow ? FrameFate::kTxOverflow : FrameFate::kSampleOverrun);
  }
}

void SimRig::frame_out(const wire::RigFrame& f, std::uint8_t* buf, std::size_t n) {
  report_skipped(f.seq);
  expected_seq_ = f.seq + 1;
  FrameFate fate = FrameFate::kSent;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (!pty_) {
    fate = FrameFate::kUnplugged;
  } else if (now_us_ < stall_until_us_) {
    fate = FrameFate::kStalled;
  } else if (faults_.drop_probability > 0.0 && u(rng_) < faults_.drop_probability) {
    fate = FrameFate::kDropped;
  } else {
    if (faults_.corrupt_probability > 0.0 && u(rng_) < faults_.corrupt_probability) {
      fate = FrameFate::kCorrupted;
      flip_distinct_bits(buf, n, 1 + static_cast<int>(rng_() % 3), rng_);
    }
    queue_bytes(buf, n);
  }
  report(f, fate);
}

void SimRig::run() {
  const std::int64_t t0 = steady_us() - static_cast<std::int64_t>(now_us_);  // board time goes on from boot
  std::uint8_t rx[512];
  while (worker_.running()) {
    const TimeUs now = static_cast<TimeUs>(steady_us() - t0);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      now_us_ = now;
      // one-shot controls
      if (stall_request_ms_ > 0) {
        stall_until_us_ = now + static_cast<TimeUs>(stall_request_ms_) * 1000;
        stall_request_ms_ = 0;
      }
      if (unplug_request_ms_ >= 0 && pty_) {
        pty_->hangup();
        unplugged_pty_ = std::move(pty_);
        tx_.clear();
        if (!cfg_.symlink.empty()) ::unlink(cfg_.symlink.c_str());
        current_path_.clear();
        unplugged_.store(true);
        replug_at_us_ = now + static_cast<TimeUs>(unplug_request_ms_) * 1000;
        unplug_request_ms_ = -1;
        ++stats_.unplugs;
      }
      if (!pty_ && now >= replug_at_us_) {
        pty_ = std::make_unique<Pty>();
        unplugged_pty_.reset();
        if (!cfg_.symlink.empty()) update_symlink(cfg_.symlink, pty_->slave_path());
        current_path_ = pty_->slave_path();
        const std::uint8_t delim = wire::kDelimiter;
        queue_bytes(&delim, 1);  // a sender emits one delimiter before its first frame
        if (unplug_power_cycle_) boot(now);
        unplugged_.store(false);
      }
      if (reset_request_) {
        reset_request_ = false;
        boot(now);
      }
      if (garbage_request_ > 0 && pty_) {
        for (std::size_t k = 0; k < garbage_request_; ++k) tx_.push_back(static_cast<std::uint8_t>(rng_()));
        stats_.garbage_bytes += garbage_request_;
        garbage_request_ = 0;
      }
      // host commands into the board's rx ring, handled by the next main-loop pass
      if (pty_) {
        for (;;) {
          const ssize_t r = ::read(pty_->master_fd(), rx, sizeof rx);
          if (r <= 0) break;
          board_->receive(rx, static_cast<std::size_t>(r));
        }
      }
      board_->poll(now);
      // the sampling ticks that are due, each at its own time, each followed by a main-loop
      // pass: when this thread was descheduled the whole simulated MCU paused (interrupt and
      // main loop alike), so it catches up without a sample overrun the MCU would not have;
      // the uart drains every kBurst ticks, and a host that does not read fills the tx ring
      int ticks = 0;
      while (now >= board_->next_tick_us()) {
        const TimeUs t = board_->next_tick_us();
        MotionSample ms = last_motion_;
        // a source starts with the first stream, so a script or recording plays from its start
        if (motion_ && (motion_started_ || board_->app().streaming())) {
          if (!motion_started_) {
            motion_started_ = true;
            motion_t0_us_ = t;
            motion_->at(0, last_motion_);
            ms = last_motion_;
          }
          motion_->at(t - motion_t0_us_, ms);
        }
        std::int64_t di = ms.insertion_counts - last_motion_.insertion_counts;
        std::int64_t dt = ms.twist_counts - last_motion_.twist_counts;
        last_motion_ = ms;
        if (step_samples_ > 0) {
          const std::int64_t si = step_ins_ / step_samples_;
          const std::int64_t st = step_tw_ / step_samples_;
          step_ins_ -= si;
          step_tw_ -= st;
          --step_samples_;
          di += si;
          dt += st;
        }
        board_->move(di, dt);
        board_->set_inputs(inputs_ | (motion_ ? ms.inputs : 0u));
        board_->tick();
        board_->poll(t);
        if (++ticks % kBurst == 0) flush_tx();
      }
      report_skipped(board_->app().seq());
      flush_tx();
    }
    const std::int64_t wake = t0 + static_cast<std::int64_t>(std::min<TimeUs>(board_->next_tick_us(), now + 1000));
    const std::int64_t sleep_us = wake - steady_us();
    if (sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
  }
}

}  // namespace cathlab::rig
