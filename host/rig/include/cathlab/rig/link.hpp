// link — the host end of the rig wire.
//
// One reader thread owns the port. Per connection it: opens the port (PortOpener), flushes
// stale input, sends request_info and waits for DeviceInfo (retrying), refuses a device whose
// protocol version this host does not read (LinkState::kIncompatible, with a message saying
// which side to update), sets the rate, starts the stream, and then decodes frames into a
// bounded lock-free SPSC queue for the consumer (the simulation loop).
//
// Failure handling, all counted in LinkStats:
//  - CRC / COBS / framing / protobuf errors: the frame is dropped by the shared decoder
//    (wire/codec.hpp); the next good frame resumes the stream. Counts are absolute, so a lost
//    frame loses no motion — only resolution in time.
//  - sequence gaps: counted (gaps, lost frames) with SeqTracker; the sample after a gap
//    carries lost_before.
//  - stall: no frame for stall_timeout_ms → kStalled; start_stream is re-sent (a device that
//    reset stops streaming); after stall_reconnect_ms the port is dropped and reopened.
//  - unplug: the port reports kClosed → kDown; the opener is retried every
//    reconnect_interval_ms until the rig is back.
// After the handshake the link sends clear_status, so the frames' sticky status shows only what
// happens in this session; what the device had set before (DeviceInfo.status at connect, or in
// the DeviceInfo a restarted device sends) is kept in LinkStats::status_at_connect.
// Every connection (and a device restart seen as seq going backwards) gets a new epoch; the
// consumer's RigTracker re-zeroes against its held state at an epoch change, so the motion
// never jumps (rig_state.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cathlab/rig/port.hpp"
#include "cathlab/rig/worker.hpp"
#include "cathlab/rig/spsc_queue.hpp"
#include "cathlab/units.hpp"
#include "cathlab/wire/codec.hpp"

namespace cathlab::rig {

// one accepted RigFrame as the consumer sees it
struct RigSample {
  std::uint32_t seq{0};
  TimeUs t_us{0};              // device time of the sample
  std::int64_t arrival_ns{0};  // host steady clock when the read that completed it returned
  Counts insertion{};
  Counts twist{};
  std::uint32_t inputs{0};
  std::uint32_t status{0};
  std::uint32_t sample_period_us{0};
  std::uint32_t epoch{0};        // connection number; changes at every (re)connect / device restart
  std::uint32_t lost_before{0};  // frames lost (seq gap) right before this one
  Counts insertion_index{};      // counts latched at the last index pulse (INPUT_*_INDEX: new)
  Counts twist_index{};          // (not in recordings: diagnostics and the bench test)
  // the box the sample came from, from its DeviceInfo (recordings: the file's device line):
  // its uid and nominal scales (nominal_calibration), which a RigTracker holding a nominal
  // calibration follows; 0 = not known
  std::uint32_t device_uid{0};
  double nominal_mm_per_count{0.0};
  double nominal_rad_per_count{0.0};
};

struct LinkConfig {
  PortOpener open;                  // required
  std::uint32_t rate_hz{1000};      // rate to ask for; 0 keeps the device's
  int handshake_timeout_ms{300};    // per request_info attempt
  int handshake_attempts{3};
  int stall_timeout_ms{100};        // no frame this long while streaming = stalled (≥ 5 sample periods)
  int stall_reconnect_ms{1500};     // stalled this long = drop the port and reopen it (≥ 15 periods)
  int reconnect_interval_ms{100};   // between attempts to open the port
  int incompatible_retry_ms{2000};  // between attempts after a protocol mismatch
  int read_timeout_ms{5};           // reader wake-up period when idle
  int ping_interval_ms{500};        // round-trip probes for the latency estimate; 0 = off
  std::size_t queue_capacity{8192};
  int realtime_priority{0};         // >0: ask SCHED_FIFO at this priority for the reader (best effort)
};
// throws std::invalid_argument naming the field
void validate(const LinkConfig& c);

// a link to a pty that a test or benchmark floods with frames: the device's rate kept, no pings,
// stalled only after 1 s, and no reconnect for a minute (a reconnect flushes bytes in flight)
LinkConfig flood_link_config(const std::string& pty_path);

enum class LinkState : std::uint8_t { kStopped, kConnecting, kHandshake, kStreaming, kStalled, kDown, kIncompatible };
const char* link_state_name(LinkState s);

struct LinkStats {
  LinkState state{LinkState::kStopped};
  std::uint64_t frames{0};          // accepted RigFrames
  std::uint64_t bytes{0};
  std::uint64_t lost{0};            // frames missing from seq gaps
  std::uint64_t gaps{0};
  std::uint64_t duplicates{0};
  std::uint64_t restarts{0};        // seq went backwards (device reset)
  std::uint64_t crc_errors{0};
  std::uint64_t cobs_errors{0};
  std::uint64_t framing_errors{0};  // oversize, too short
  std::uint64_t mid_frame_starts{0};  // joined a stream mid-frame (normal at connect; not an error)
  std::uint64_t decode_errors{0};   // protobuf, no body, unexpected message
  std::uint64_t stalls{0};
  std::uint64_t connects{0};        // successful handshakes
  std::uint64_t disconnects{0};     // port closed under us or dropped after a stall
  std::uint64_t open_failures{0};
  std::uint64_t handshake_failures{0};
  std::uint64_t queue_overflows{0}; // consumer too slow: samples dropped
  double frames_per_s{0.0};         // over the last second
  double rtt_us{0.0};               // last ping round trip; one-way latency ≈ rtt/2
  double consumer_latency_us{0.0};  // mean arrival → pop over the last pops (EWMA, 1/64)
  bool have_info{false};
  bool realtime{false};             // the reader got SCHED_FIFO
  wire::DeviceInfo info{};
  // the sticky status the device reported in its DeviceInfo at the last connect (or restart),
  // before the link cleared it: e.g. a watchdog reset that happened before the host was there
  std::uint32_t status_at_connect{0};
  std::string port_name;
  std::string last_error;
  std::uint64_t errors() const { return crc_errors + cobs_errors + framing_errors + decode_errors; }
};

class Link {
 public:
  explicit Link(LinkConfig config);  // validates; does not start
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  void start();
  void stop();  // joins the reader; closes the port

  // consumer side (one thread): the next sample, if any
  bool pop(RigSample& out);

  // any thread: queue a command for the device (sent by the reader while connected)
  void send(const wire::HostCommand& cmd);
  void bench_motion(std::int32_t insertion_delta, std::int32_t twist_delta, std::uint32_t samples,
                    std::uint32_t inputs);

  LinkState state() const { return state_.load(std::memory_order_acquire); }
  LinkStats stats() const;
  static std::int64_t now_ns();

 private:
  struct Connection;
  void run();
  bool handshake(BytePort& port, Connection& c);
  void stream(BytePort& port, Connection& c);
  bool write_command(BytePort& port, const wire::HostCommand& cmd);
  bool flush_outbox(BytePort& port);
  void on_message(BytePort& port, Connection& c, const wire::DeviceMessage& m, std::int64_t arrival_ns);
  void set_state(LinkState s);
  void set_error(std::string e);
  void publish(Connection* c);
  bool sleep_while_running(int ms);

  LinkConfig cfg_;
  SpscQueue<RigSample> queue_;
  Worker worker_;
  std::atomic<LinkState> state_{LinkState::kStopped};

  // reader-owned totals, published to shared_ under mutex_
  LinkStats acc_;
  mutable std::mutex mutex_;
  LinkStats shared_;
  std::vector<wire::HostCommand> outbox_;  // under mutex_
  std::uint32_t epoch_{0};

  // consumer-owned
  std::atomic<double> consumer_latency_us_{0.0};
};

}  // namespace cathlab::rig
