// the link's reader thread: connect → handshake → stream, and back to connect on any loss.
#include "cathlab/rig/link.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>

#include "cathlab/rig/calibration.hpp"
#include "cathlab/wire/protocol_version.hpp"
#include "cathlab/wire/sequence.hpp"

namespace cathlab::rig {

namespace {
constexpr int kWriteTimeoutMs = 100;
// set_rate takes effect at the next tick; this many frames later at the old period it was lost
constexpr int kFramesBeforeRateResend = 50;
constexpr int kRateResends = 3;

wire::HostCommand command_of(pb_size_t tag) {
  wire::HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = tag;
  return c;
}
}  // namespace

struct Link::Connection {
  wire::DeviceMessageDecoder decoder;
  wire::SeqTracker seq;
  wire::DecoderStats counted{};  // decoder stats already added to the totals
  std::int64_t last_frame_ns{0};
  std::int64_t stall_since_ns{0};
  std::int64_t last_restart_ns{0};
  bool stalled{false};
  bool have_info{false};
  std::uint32_t ping_token{0};
  std::int64_t ping_sent_ns{0};
  bool ping_outstanding{false};
  std::int64_t window_start_ns{0};
  std::uint64_t window_frames{0};
  std::int64_t period_ns{0};  // the device's sample period, from its frames
  // a requested rate's period, until a frame reports it: the firmware applies set_rate at a
  // tick boundary (the first frames still carry the old period), so a slower rate would
  // otherwise look like a stall between the last old-period frame and the first new one
  std::int64_t requested_period_ns{0};
  // frames still at the old period since set_rate was (re)sent, and the re-sends: a command byte
  // lost on the way (a UART overrun while the device boots) would otherwise leave the old rate
  int frames_at_old_rate{0};
  int rate_resends{0};
  std::vector<std::uint8_t> pending;  // bytes read after the DeviceInfo in the handshake's last read
  // the connected box, stamped on every sample
  std::uint32_t device_uid{0};
  double nominal_mm_per_count{0.0};
  double nominal_rad_per_count{0.0};
  void identify(const wire::DeviceInfo& info) {
    const Calibration n = nominal_calibration(info);
    device_uid = info.device_uid;
    nominal_mm_per_count = n.insertion.scale;
    nominal_rad_per_count = n.twist.scale;
  }
};

void validate(const LinkConfig& c) {
  auto need = [](bool ok, const char* field, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("LinkConfig.") + field + ": " + what);
  };
  need(static_cast<bool>(c.open), "open", "a port opener is required");
  need(c.handshake_timeout_ms > 0, "handshake_timeout_ms", "must be > 0");
  need(c.handshake_attempts > 0, "handshake_attempts", "must be > 0");
  need(c.stall_timeout_ms > 0, "stall_timeout_ms", "must be > 0");
  need(c.stall_reconnect_ms >= c.stall_timeout_ms, "stall_reconnect_ms", "must be >= stall_timeout_ms");
  need(c.reconnect_interval_ms > 0, "reconnect_interval_ms", "must be > 0");
  need(c.incompatible_retry_ms > 0, "incompatible_retry_ms", "must be > 0");
  need(c.read_timeout_ms > 0 && c.read_timeout_ms <= c.stall_timeout_ms, "read_timeout_ms",
       "must be in (0, stall_timeout_ms]");
  need(c.ping_interval_ms >= 0, "ping_interval_ms", "must be >= 0");
  need(c.queue_capacity >= 2, "queue_capacity", "must be >= 2");
  need(c.realtime_priority >= 0 && c.realtime_priority <= 99, "realtime_priority", "must be in [0, 99]");
}

LinkConfig flood_link_config(const std::string& pty_path) {
  LinkConfig lc;
  lc.open = [pty_path] { return std::make_unique<PosixPort>(pty_path); };
  lc.rate_hz = 0;
  lc.ping_interval_ms = 0;
  lc.stall_timeout_ms = 1000;
  lc.stall_reconnect_ms = 60000;
  return lc;
}

const char* link_state_name(LinkState s) {
  switch (s) {
    case LinkState::kStopped: return "stopped";
    case LinkState::kConnecting: return "connecting";
    case LinkState::kHandshake: return "handshake";
    case LinkState::kStreaming: return "streaming";
    case LinkState::kStalled: return "stalled";
    case LinkState::kDown: return "down";
    case LinkState::kIncompatible: return "incompatible";
  }
  return "unknown";
}

std::int64_t Link::now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Link::Link(LinkConfig config) : cfg_(std::move(config)), queue_((validate(cfg_), cfg_.queue_capacity)) {}

Link::~Link() { stop(); }

void Link::start() {
  worker_.start([this] { run(); });
}

void Link::stop() {
  worker_.stop();
  set_state(LinkState::kStopped);
  publish(nullptr);
}

bool Link::pop(RigSample& out) {
  if (!queue_.pop(out)) return false;
  const double lat_us = static_cast<double>(now_ns() - out.arrival_ns) * 1e-3;
  const double prev = consumer_latency_us_.load(std::memory_order_relaxed);
  consumer_latency_us_.store(prev == 0.0 ? lat_us : prev + (lat_us - prev) / 64.0, std::memory_order_relaxed);
  return true;
}

void Link::send(const wire::HostCommand& cmd) {
  std::lock_guard<std::mutex> lock(mutex_);
  outbox_.push_back(cmd);
}

void Link::bench_motion(std::int32_t insertion_delta, std::int32_t twist_delta, std::uint32_t samples,
                        std::uint32_t inputs) {
  wire::HostCommand c = command_of(cathlab_rig_HostCommand_bench_motion_tag);
  c.body.bench_motion.insertion_delta_counts = insertion_delta;
  c.body.bench_motion.twist_delta_counts = twist_delta;
  c.body.bench_motion.samples = samples;
  c.body.bench_motion.inputs = inputs;
  send(c);
}

LinkStats Link::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  LinkStats s = shared_;
  s.state = state();
  s.consumer_latency_us = consumer_latency_us_.load(std::memory_order_relaxed);
  return s;
}

void Link::set_state(LinkState s) { state_.store(s, std::memory_order_release); }

void Link::set_error(std::string e) { acc_.last_error = std::move(e); }

// folds the connection's decoder counters into the totals and makes them visible
void Link::publish(Connection* c) {
  if (c != nullptr) {
    const wire::DecoderStats now = c->decoder.stats();
    const wire::DecoderStats& was = c->counted;
    acc_.bytes += now.frames.bytes - was.frames.bytes;
    acc_.crc_errors += now.frames.crc - was.frames.crc;
    acc_.cobs_errors += now.frames.cobs - was.frames.cobs;
    acc_.framing_errors += (now.frames.oversize - was.frames.oversize) + (now.frames.too_short - was.frames.too_short);
    acc_.mid_frame_starts += now.frames.mid_frame_start - was.frames.mid_frame_start;
    acc_.decode_errors += (now.protobuf - was.protobuf) + (now.no_body - was.no_body);
    c->counted = now;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  shared_ = acc_;
}

bool Link::sleep_while_running(int ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (worker_.running() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(ms, 5)));
  }
  return worker_.running();
}

bool Link::write_command(BytePort& port, const wire::HostCommand& cmd) {
  std::uint8_t buf[wire::kMaxHostFrameBytes];
  const std::size_t n = wire::encode_host_command(cmd, buf, sizeof buf);
  if (n == 0) return true;  // cannot happen for bounded messages; nothing to send
  const IoResult r = port.write(buf, n, kWriteTimeoutMs);
  if (r.status == IoStatus::kOk) return true;
  if (r.status == IoStatus::kTimeout) {
    set_error("write to " + port.name() + " timed out");
    return true;  // a full tx buffer is not a disconnect; the stall logic decides
  }
  set_error("write to " + port.name() + ": " + port.last_error());
  return false;
}

bool Link::flush_outbox(BytePort& port) {
  std::vector<wire::HostCommand> out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out.swap(outbox_);
  }
  for (const auto& c : out) {
    if (!write_command(port, c)) return false;
  }
  return true;
}

void Link::run() {
  if (cfg_.realtime_priority > 0) {
    // wake-up latency under load is the scheduler's; SCHED_FIFO needs rtprio rights (limits.conf)
    sched_param sp{};
    sp.sched_priority = cfg_.realtime_priority;
    acc_.realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    if (!acc_.realtime) set_error("SCHED_FIFO refused for the reader (no rtprio rights): running at normal priority");
  }
  while (worker_.running()) {
    set_state(LinkState::kConnecting);
    publish(nullptr);
    std::unique_ptr<BytePort> port;
    try {
      port = cfg_.open();
    } catch (const std::exception& e) {
      ++acc_.open_failures;
      set_error(e.what());
    }
    if (!port) {
      set_state(LinkState::kDown);
      publish(nullptr);
      sleep_while_running(cfg_.reconnect_interval_ms);
      continue;
    }
    acc_.port_name = port->name();
    port->flush_input();
    auto conn = std::make_unique<Connection>();
    set_state(LinkState::kHandshake);
    publish(nullptr);
    if (handshake(*port, *conn)) {
      stream(*port, *conn);
    }
    publish(conn.get());
    port.reset();
    if (!worker_.running()) break;
    if (state() == LinkState::kIncompatible) {
      publish(nullptr);
      sleep_while_running(cfg_.incompatible_retry_ms);
    } else {
      set_state(LinkState::kDown);
      publish(nullptr);
      sleep_while_running(cfg_.reconnect_interval_ms);
    }
  }
}

bool Link::handshake(BytePort& port, Connection& c) {
  std::uint8_t buf[512];
  // after the flush the line is taken to be at a frame boundary, so the first reply (often the
  // only one: an idle device sends nothing else) is not thrown away as a mid-frame start. If
  // the device was streaming, the cut frame fails its check; that is joining noise, not an
  // error, and is counted as such below.
  c.decoder.push(wire::kDelimiter);
  // and, as every sender does, one delimiter before our first frame
  const std::uint8_t delim = wire::kDelimiter;
  if (port.write(&delim, 1, kWriteTimeoutMs).status == IoStatus::kClosed) {
    set_error("write to " + port.name() + ": " + port.last_error());
    ++acc_.disconnects;
    return false;
  }
  for (int attempt = 0; attempt < cfg_.handshake_attempts && worker_.running(); ++attempt) {
    if (!write_command(port, command_of(cathlab_rig_HostCommand_request_info_tag))) return false;
    const std::int64_t deadline = now_ns() + std::int64_t{cfg_.handshake_timeout_ms} * 1000000;
    while (worker_.running() && now_ns() < deadline) {
      const IoResult r = port.read(buf, sizeof buf, cfg_.read_timeout_ms);
      if (r.status == IoStatus::kClosed || r.status == IoStatus::kError) {
        set_error(port.name() + ": " + port.last_error() + " during handshake");
        ++acc_.disconnects;
        return false;
      }
      // frames of a device that is already streaming are skipped until it has identified itself
      for (std::size_t i = 0; i < r.bytes; ++i) {
        if (!c.decoder.push(buf[i])) continue;
        const wire::DeviceMessage& m = c.decoder.message();
        if (m.which_body != cathlab_rig_DeviceMessage_info_tag) continue;
        const wire::DeviceInfo& info = m.body.info;
        acc_.info = info;
        acc_.have_info = true;
        const auto v = wire::check_protocol_version(info.protocol_version);
        if (v != wire::VersionCheck::kOk) {
          set_error("device on " + port.name() + " speaks protocol " + std::to_string(info.protocol_version) +
                    ", this host reads " + std::to_string(wire::kMinProtocolVersion) + ".." +
                    std::to_string(wire::kProtocolVersion) + ": " + wire::version_check_message(v));
          ++acc_.handshake_failures;
          set_state(LinkState::kIncompatible);
          return false;
        }
        c.have_info = true;
        c.identify(info);
        acc_.status_at_connect = info.status;
        if (info.sample_rate_hz > 0) c.period_ns = 1000000000 / std::int64_t{info.sample_rate_hz};
        if (cfg_.rate_hz != 0 && cfg_.rate_hz != info.sample_rate_hz) {
          if (cfg_.rate_hz < info.min_rate_hz || cfg_.rate_hz > info.max_rate_hz) {
            set_error("rate " + std::to_string(cfg_.rate_hz) + " Hz outside the device's " +
                      std::to_string(info.min_rate_hz) + ".." + std::to_string(info.max_rate_hz) +
                      " Hz; keeping " + std::to_string(info.sample_rate_hz) + " Hz");
          } else {
            c.requested_period_ns = 1000000000 / std::int64_t{cfg_.rate_hz};
            c.period_ns = std::max(c.period_ns, c.requested_period_ns);
            wire::HostCommand sr = command_of(cathlab_rig_HostCommand_set_rate_tag);
            sr.body.set_rate.rate_hz = cfg_.rate_hz;
            if (!write_command(port, sr)) return false;
          }
        }
        // the device's sticky bits are kept above; from here the frames show this session's
        if (info.status != 0 && !write_command(port, command_of(cathlab_rig_HostCommand_clear_status_tag))) return false;
        if (!write_command(port, command_of(cathlab_rig_HostCommand_start_stream_tag))) return false;
        ++acc_.connects;
        ++epoch_;
        // rejects before the device identified itself are the join, not link errors
        const wire::DecoderStats joined = c.decoder.stats();
        acc_.mid_frame_starts += joined.errors();
        c.counted = joined;
        c.counted.frames.bytes = 0;
        c.pending.assign(buf + i + 1, buf + r.bytes);
        return true;
      }
    }
  }
  if (worker_.running()) {
    ++acc_.handshake_failures;
    set_error("no DeviceInfo from " + port.name() + " after " + std::to_string(cfg_.handshake_attempts) +
              " request_info attempts of " + std::to_string(cfg_.handshake_timeout_ms) + " ms");
  }
  return false;
}

void Link::on_message(BytePort& port, Connection& c, const wire::DeviceMessage& m, std::int64_t arrival_ns) {
  switch (m.which_body) {
    case cathlab_rig_DeviceMessage_frame_tag: {
      const wire::RigFrame& f = m.body.frame;
      const wire::SeqEvent ev = c.seq.on_frame(f.seq);
      if (ev == wire::SeqEvent::kDuplicate) {
        ++acc_.duplicates;
        return;
      }
      RigSample s;
      if (ev == wire::SeqEvent::kGap) {
        ++acc_.gaps;
        acc_.lost += c.seq.gap();
        s.lost_before = c.seq.gap();
      } else if (ev == wire::SeqEvent::kBackward) {
        // the device restarted under us: its counters restarted too, so the consumer re-zeroes
        ++acc_.restarts;
        ++epoch_;
      }
      ++acc_.frames;
      ++c.window_frames;
      c.last_frame_ns = arrival_ns;
      c.period_ns = std::int64_t{f.sample_period_us} * 1000;
      if (c.requested_period_ns != 0) {
        // rounded to the microsecond by the device
        if (std::abs(c.period_ns - c.requested_period_ns) < 1000) {
          c.requested_period_ns = 0;
        } else if (++c.frames_at_old_rate >= kFramesBeforeRateResend) {
          c.frames_at_old_rate = 0;
          if (c.rate_resends++ < kRateResends) {
            wire::HostCommand sr = command_of(cathlab_rig_HostCommand_set_rate_tag);
            sr.body.set_rate.rate_hz = cfg_.rate_hz;
            write_command(port, sr);
          } else {
            set_error("the device on " + port.name() + " kept " + std::to_string(1000000 / std::max(1u, f.sample_period_us)) +
                      " Hz after " + std::to_string(kRateResends + 1) + " requests for " + std::to_string(cfg_.rate_hz) +
                      " Hz");
            c.requested_period_ns = 0;
          }
        }
        c.period_ns = std::max(c.period_ns, c.requested_period_ns);
      }
      if (c.stalled) {
        c.stalled = false;
        set_state(LinkState::kStreaming);
      }
      s.seq = f.seq;
      s.t_us = f.t_us;
      s.arrival_ns = arrival_ns;
      s.insertion = Counts(f.insertion_counts);
      s.twist = Counts(f.twist_counts);
      s.inputs = f.inputs;
      s.status = f.status;
      s.sample_period_us = f.sample_period_us;
      s.insertion_index = Counts(f.insertion_index_counts);
      s.twist_index = Counts(f.twist_index_counts);
      s.epoch = epoch_;
      s.device_uid = c.device_uid;
      s.nominal_mm_per_count = c.nominal_mm_per_count;
      s.nominal_rad_per_count = c.nominal_rad_per_count;
      if (!queue_.push(s)) ++acc_.queue_overflows;
      return;
    }
    case cathlab_rig_DeviceMessage_info_tag:
      acc_.info = m.body.info;
      c.identify(m.body.info);
      // a device that sends DeviceInfo on its own has reset: keep what it reports, clear it,
      // and ask it to stream again
      if (!m.body.info.streaming) {
        acc_.status_at_connect = m.body.info.status;
        if (m.body.info.status != 0) write_command(port, command_of(cathlab_rig_HostCommand_clear_status_tag));
        write_command(port, command_of(cathlab_rig_HostCommand_start_stream_tag));
      }
      return;
    case cathlab_rig_DeviceMessage_pong_tag:
      if (c.ping_outstanding && m.body.pong.token == c.ping_token) {
        acc_.rtt_us = static_cast<double>(arrival_ns - c.ping_sent_ns) * 1e-3;
        c.ping_outstanding = false;
      }
      return;
    default:
      ++acc_.decode_errors;
      return;
  }
}

void Link::stream(BytePort& port, Connection& c) {
  std::uint8_t buf[4096];
  set_state(LinkState::kStreaming);
  const std::int64_t t0 = now_ns();
  c.last_frame_ns = t0;
  c.window_start_ns = t0;
  c.last_restart_ns = t0;
  std::int64_t last_ping = t0;
  for (const std::uint8_t b : c.pending) {
    if (c.decoder.push(b)) on_message(port, c, c.decoder.message(), t0);
  }
  c.pending.clear();
  const std::int64_t stall_cfg_ns = std::int64_t{cfg_.stall_timeout_ms} * 1000000;
  const std::int64_t stall_reconnect_cfg_ns = std::int64_t{cfg_.stall_reconnect_ms} * 1000000;
  while (worker_.running()) {
    if (!flush_outbox(port)) {
      ++acc_.disconnects;
      return;
    }
    const IoResult r = port.read(buf, sizeof buf, cfg_.read_timeout_ms);
    const std::int64_t now = now_ns();
    if (r.status == IoStatus::kClosed || r.status == IoStatus::kError) {
      set_error(port.name() + ": " + port.last_error());
      ++acc_.disconnects;
      return;
    }
    for (std::size_t i = 0; i < r.bytes; ++i) {
      if (c.decoder.push(buf[i])) on_message(port, c, c.decoder.message(), now);
    }
    // stall: the port is open but frames stopped coming (at a slow rate, 5 periods at least)
    const std::int64_t quiet = now - c.last_frame_ns;
    const std::int64_t stall_ns = std::max(stall_cfg_ns, 5 * c.period_ns);
    const std::int64_t stall_reconnect_ns = std::max(stall_reconnect_cfg_ns, 15 * c.period_ns);
    if (quiet > stall_ns) {
      if (!c.stalled) {
        c.stalled = true;
        ++acc_.stalls;
        acc_.frames_per_s = 0.0;
        set_error("no frame from " + port.name() + " for " + std::to_string(stall_ns / 1000000) + " ms");
        set_state(LinkState::kStalled);
      }
      if (quiet > stall_reconnect_ns) {
        set_error("stalled for " + std::to_string(stall_reconnect_ns / 1000000) + " ms: reopening " + port.name());
        ++acc_.disconnects;
        publish(&c);
        return;
      }
      if (now - c.last_restart_ns > stall_ns) {
        c.last_restart_ns = now;
        if (!write_command(port, command_of(cathlab_rig_HostCommand_start_stream_tag))) {
          ++acc_.disconnects;
          return;
        }
      }
    }
    if (cfg_.ping_interval_ms > 0 && now - last_ping > std::int64_t{cfg_.ping_interval_ms} * 1000000) {
      last_ping = now;
      wire::HostCommand p = command_of(cathlab_rig_HostCommand_ping_tag);
      p.body.ping.token = ++c.ping_token;
      c.ping_sent_ns = now_ns();
      c.ping_outstanding = true;
      if (!write_command(port, p)) {
        ++acc_.disconnects;
        return;
      }
    }
    if (now - c.window_start_ns >= 1000000000) {
      acc_.frames_per_s = static_cast<double>(c.window_frames) * 1e9 / static_cast<double>(now - c.window_start_ns);
      c.window_frames = 0;
      c.window_start_ns = now;
    }
    publish(&c);
  }
  // stopped by the host: leave the device quiet (the next connect starts it again)
  write_command(port, command_of(cathlab_rig_HostCommand_stop_stream_tag));
}

}  // namespace cathlab::rig
