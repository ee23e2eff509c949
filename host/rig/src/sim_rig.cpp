#include "cathlab/rig/sim_rig.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>

#include "cathlab/rig/port.hpp"

namespace cathlab::rig {
namespace {

std::int64_t steady_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

SimRig::SimRig(SimRigConfig cfg) : cfg_(std::move(cfg)), device_(cfg_.device), rng_(cfg_.faults.seed) {
  faults_ = cfg_.faults;
  open_pty();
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
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void SimRig::stop() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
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
  s.commands = device_.commands();
  return s;
}

void SimRig::queue_bytes(const std::uint8_t* p, std::size_t n) { tx_.insert(tx_.end(), p, p + n); }

void SimRig::flush_tx() {
  if (!pty_ || tx_.empty()) return;
  const ssize_t w = ::write(pty_->master_fd(), tx_.data(), tx_.size());
  if (w > 0) tx_.erase(tx_.begin(), tx_.begin() + w);
}

// called with mutex_ held (from run)
void SimRig::emit(const wire::DeviceMessage& m, TimeUs now_us) {
  std::uint8_t buf[wire::kMaxDeviceFrameBytes];
  const std::size_t n = wire::encode_device_message(m, buf, sizeof buf);
  if (n == 0) return;
  if (m.which_body != cathlab_rig_DeviceMessage_frame_tag) {
    // a delimiter first: a host that just connected decodes the reply even if it missed
    // every byte before (an idle delimiter costs one byte and is no error)
    if (pty_) {
      const std::uint8_t d = wire::kDelimiter;
      queue_bytes(&d, 1);
      queue_bytes(buf, n);
    }
    return;
  }
  ++stats_.frames;
  FrameFate fate = FrameFate::kSent;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (!pty_) {
    fate = FrameFate::kUnplugged;
  } else if (now_us < stall_until_us_) {
    fate = FrameFate::kStalled;
  } else if (faults_.drop_probability > 0.0 && u(rng_) < faults_.drop_probability) {
    fate = FrameFate::kDropped;
  } else if (tx_.size() + n > cfg_.tx_buffer_bytes) {
    fate = FrameFate::kTxOverflow;
    device_.raise_status(cathlab_rig_StatusBit_STATUS_TX_DROPPED);
  } else {
    if (faults_.corrupt_probability > 0.0 && u(rng_) < faults_.corrupt_probability) {
      fate = FrameFate::kCorrupted;
      // 1..3 distinct bits (the same bit twice would be no corruption)
      const int flips = 1 + static_cast<int>(rng_() % 3);
      std::size_t done[3] = {};
      for (int k = 0; k < flips; ++k) {
        std::size_t bit = rng_() % (n * 8);
        for (int g = 0; g < k; ++g) {
          if (done[g] == bit) {
            bit = rng_() % (n * 8);
            g = -1;
          }
        }
        done[k] = bit;
        buf[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      }
    }
    queue_bytes(buf, n);
  }
  switch (fate) {
    case FrameFate::kSent: ++stats_.sent; break;
    case FrameFate::kDropped: ++stats_.dropped; break;
    case FrameFate::kCorrupted: ++stats_.corrupted; break;
    case FrameFate::kStalled: ++stats_.stalled; break;
    case FrameFate::kUnplugged: ++stats_.unplugged; break;
    case FrameFate::kTxOverflow: ++stats_.tx_overflow; break;
  }
  if (on_frame_) on_frame_(m.body.frame, fate);
}

void SimRig::run() {
  const std::int64_t t0 = steady_us();
  TimeUs next_sample = 0;
  std::uint8_t rx[512];
  std::uint8_t first_delim = wire::kDelimiter;
  queue_bytes(&first_delim, 1);  // a sender emits one delimiter before its first frame
  while (running_.load()) {
    const TimeUs now = static_cast<TimeUs>(steady_us() - t0);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const EmitFn out = [this, now](const wire::DeviceMessage& m) { emit(m, now); };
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
        queue_bytes(&first_delim, 1);
        if (unplug_power_cycle_) device_.reset(now, out);
        unplugged_.store(false);
      }
      if (reset_request_) {
        reset_request_ = false;
        device_.reset(now, out);
      }
      if (garbage_request_ > 0 && pty_) {
        for (std::size_t k = 0; k < garbage_request_; ++k) tx_.push_back(static_cast<std::uint8_t>(rng_()));
        stats_.garbage_bytes += garbage_request_;
        garbage_request_ = 0;
      }
      // host commands
      if (pty_) {
        for (;;) {
          const ssize_t r = ::read(pty_->master_fd(), rx, sizeof rx);
          if (r <= 0) break;
          device_.feed(rx, static_cast<std::size_t>(r), now, out);
        }
      }
      // sample ticks that are due
      int ticks = 0;
      while (now >= next_sample && ticks < 8) {
        MotionSample ms = last_motion_;
        // a source starts with the first stream, so a script or recording plays from its start
        if (motion_ && (motion_started_ || device_.streaming())) {
          if (!motion_started_) {
            motion_started_ = true;
            motion_t0_us_ = next_sample;
            motion_->at(0, last_motion_);
            ms = last_motion_;
          }
          motion_->at(next_sample - motion_t0_us_, ms);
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
        device_.move(di, dt);
        device_.set_inputs(inputs_ | (motion_ ? ms.inputs : 0u));
        device_.sample(next_sample, out);
        next_sample += device_.period_us();
        ++ticks;
      }
      if (now >= next_sample) {
        // fell behind by more than a burst: skip ahead and say so, as the firmware does
        device_.raise_status(cathlab_rig_StatusBit_STATUS_SAMPLE_OVERRUN);
        next_sample = now + device_.period_us();
      }
      flush_tx();
    }
    const std::int64_t wake = t0 + static_cast<std::int64_t>(std::min<TimeUs>(next_sample, now + 1000));
    const std::int64_t sleep_us = wake - steady_us();
    if (sleep_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
  }
}

}  // namespace cathlab::rig
