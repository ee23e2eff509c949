#include "cathlab/soak/wire_soak.hpp"

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "cathlab/rig/bit_flips.hpp"
#include "cathlab/rig/link.hpp"
#include "cathlab/rig/pty.hpp"
#include "cathlab/rig/sim_rig.hpp"

namespace cathlab::soak {

using namespace cathlab::rig;

namespace {

enum Fate : std::uint8_t { kSent = 0, kDropped = 1, kCorrupted = 2 };

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

wire::RigFrame frame_of(std::uint32_t seq) {
  wire::RigFrame f = cathlab_rig_RigFrame_init_zero;
  const std::uint64_t h = mix(seq);
  f.seq = seq;
  f.t_us = std::uint64_t{seq} * 1000u;
  f.insertion_counts = static_cast<std::int32_t>(static_cast<std::uint32_t>(h));
  f.twist_counts = static_cast<std::int32_t>(static_cast<std::uint32_t>(h >> 32));
  f.inputs = seq & 3u;
  f.sample_period_us = 1000;
  return f;
}

bool write_all(int fd, const std::uint8_t* p, std::size_t n, const std::atomic<bool>& run) {
  while (n > 0 && run.load()) {
    const ssize_t w = ::write(fd, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) return false;
    pollfd pf{fd, POLLOUT, 0};
    ::poll(&pf, 1, 50);
  }
  return n == 0;
}

}  // namespace

WireSoakResult run_wire_soak(const WireSoakConfig& cfg) {
  WireSoakResult res;
  if (cfg.frames < 2 || cfg.frames > 0xFFFFFFF0ull) {
    res.error = "WireSoakConfig.frames: must be in [2, 2^32 - 16]";
    return res;
  }
  Pty pty;
  std::vector<std::uint8_t> fate(cfg.frames, kSent);
  std::atomic<bool> run{true};
  std::atomic<bool> sender_done{false};
  std::atomic<bool> sender_streaming{false};
  std::atomic<std::uint64_t> sender_commands{0};
  std::string sender_error;

  // the sender: handshake through the device core, then the flood
  std::thread sender([&] {
    SimFirmware dev;  // the firmware answers the handshake (its boot output first)
    std::vector<std::uint8_t> out = dev.feed(nullptr, 0, 0);
    std::uint8_t rx[256];
    while (run.load() && !dev.streaming()) {
      const ssize_t r = ::read(pty.master_fd(), rx, sizeof rx);
      if (r > 0) {
        const auto reply = dev.feed(rx, static_cast<std::size_t>(r), 0);
        out.insert(out.end(), reply.begin(), reply.end());
      }
      sender_commands.store(dev.commands());
      if (!out.empty()) {
        write_all(pty.master_fd(), out.data(), out.size(), run);
        out.clear();
      }
      if (r <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    sender_streaming.store(true);
    std::mt19937_64 rng(cfg.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const std::uint64_t faulty_until = cfg.frames > cfg.clean_tail ? cfg.frames - cfg.clean_tail : 0;
    std::vector<std::uint8_t> batch;
    batch.reserve(64 * 1024);
    for (std::uint64_t k = 0; k < cfg.frames && run.load(); ++k) {
      wire::DeviceMessage m = cathlab_rig_DeviceMessage_init_zero;
      m.which_body = cathlab_rig_DeviceMessage_frame_tag;
      m.body.frame = frame_of(static_cast<std::uint32_t>(k));
      std::uint8_t b[wire::kMaxDeviceFrameBytes];
      const std::size_t n = wire::encode_device_message(m, b, sizeof b);
      if (k < faulty_until) {
        const double x = u(rng);
        if (x < cfg.drop_probability) {
          fate[k] = kDropped;
          continue;
        }
        if (x < cfg.drop_probability + cfg.corrupt_probability) {
          fate[k] = kCorrupted;
          if (rng() % 4 == 0) {
            const std::size_t at = rng() % n;
            b[at] = static_cast<std::uint8_t>(b[at] ^ (1 + rng() % 255));  // a byte overwritten
          } else {
            flip_distinct_bits(b, n, 1 + static_cast<int>(rng() % 3), rng);
          }
        }
      }
      batch.insert(batch.end(), b, b + n);
      if (batch.size() > 60 * 1024) {
        if (!write_all(pty.master_fd(), batch.data(), batch.size(), run)) break;
        batch.clear();
        // keep answering the host (a re-handshake after a stall must still find a device)
        for (ssize_t r = 0; (r = ::read(pty.master_fd(), rx, sizeof rx)) > 0;) {
          const auto reply = dev.feed(rx, static_cast<std::size_t>(r), 0);
          out.insert(out.end(), reply.begin(), reply.end());
        }
        batch.insert(batch.end(), out.begin(), out.end());
        out.clear();
      }
    }
    write_all(pty.master_fd(), batch.data(), batch.size(), run);
    sender_done.store(true);
  });

  LinkConfig lc = flood_link_config(pty.slave_path());
  lc.queue_capacity = 1u << 16;
  Link link(lc);

  const auto t0 = std::chrono::steady_clock::now();
  link.start();
  std::vector<std::uint8_t> seen(cfg.frames, 0);
  const std::uint32_t last = static_cast<std::uint32_t>(cfg.frames - 1);
  bool got_last = false;
  std::uint32_t first = 0;
  bool have_first = false;
  RigSample s;
  while (!got_last) {
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(cfg.timeout_s)) {
      const LinkStats ls = link.stats();
      res.error = "timed out after " + std::to_string(cfg.timeout_s) + " s (link " + link_state_name(ls.state) +
                  ", connects " + std::to_string(ls.connects) + ", handshake failures " +
                  std::to_string(ls.handshake_failures) + ", bytes " + std::to_string(ls.bytes) +
                  ", last error: " + ls.last_error + "; sender got " + std::to_string(sender_commands.load()) +
                  " commands, streaming " + (sender_streaming.load() ? "yes" : "no") + ")";
      break;
    }
    if (!link.pop(s)) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      continue;
    }
    ++res.accepted;
    if (s.seq >= cfg.frames || seen[s.seq]) {
      ++res.wrong;
      continue;
    }
    seen[s.seq] = 1;
    if (!have_first) {
      have_first = true;
      first = s.seq;
    }
    const wire::RigFrame want = frame_of(s.seq);
    if (s.insertion.raw != want.insertion_counts || s.twist.raw != want.twist_counts || s.t_us != want.t_us ||
        s.inputs != want.inputs || s.sample_period_us != want.sample_period_us) {
      ++res.wrong;
    }
    if (fate[s.seq] == kCorrupted) ++res.corrupted_accepted;
    if (s.seq == last) got_last = true;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // the link's counters are published after each read; give the reader a moment to finish
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  link.stop();
  run.store(false);
  sender.join();

  const LinkStats st = link.stats();
  for (std::uint64_t k = 0; k < cfg.frames; ++k) {
    if (fate[k] == kDropped) ++res.dropped;
    if (fate[k] == kCorrupted) ++res.corrupted;
  }
  res.sent = cfg.frames - res.dropped;
  if (have_first) {
    bool in_run = false;
    for (std::uint64_t k = first; k <= last; ++k) {
      if (!seen[k]) {
        ++res.missing;
        if (fate[k] == kSent) ++res.collateral;
        if (!in_run) ++res.missing_runs;
        in_run = true;
      } else {
        in_run = false;
      }
    }
  }
  res.link_lost = st.lost;
  res.link_gaps = st.gaps;
  res.link_errors = st.errors();
  res.link_crc = st.crc_errors;
  res.queue_overflows = st.queue_overflows;
  res.bytes = st.bytes;
  res.completed = got_last;
  return res;
}

}  // namespace cathlab::soak
