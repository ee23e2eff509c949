// qemu_bench_test — end to end on the bench target: boot the netduino2 image in qemu (the same
// launcher as `cathlab rig emulate`, cathlab_fw/qemu_bench.hpp), talk to it through the pty of
// its USART with the host's real serial code — cathlab_rig's PosixPort under rig::Link
// (handshake, deframing/decoding, seq tracking, stall and reconnect logic), the path the app
// uses with the box — drive a motion trajectory with bench_motion, and check every frame that
// comes back:
//   - the DeviceInfo the host got is the bench board's (bench_info.h): encoder counts per rev,
//     wheel diameter and pulley teeth, which are also the box's mechanics (mechanics.json),
//   - seq has no gap from the first frame to the last,
//   - counts (both axes) equal the injected trajectory exactly, through many 16-bit wraps both ways,
//   - index pulses and latched index counts match the trajectory's crossings of counts_per_rev,
//   - pedals follow the segments' levels after the debounce window,
//   - device time advances by the frame's sample period (continuity, not wall clock), across
//     rate changes 1 kHz -> 4 kHz -> 100 Hz,
//   - garbage and truncated commands mid-stream are flagged, and the stream goes on.
// qemu runs with -icount (virtual time from the instruction count: deterministic, no dropped
// ticks) and sleep=off, so the stream runs as fast as qemu + pty allow on this machine. Pass
// and fail depend on emulated time and on content only: the wall clock serves as a hang guard
// (no frame for kHangGuard) and for the throughput figures, which are printed and recorded
// (frames_per_s_1khz / frames_per_s_4khz), never asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "bench_info.h"
#include "cathlab/rig/calibration.hpp"
#include "cathlab/rig/recording.hpp"
#include "cathlab/rig/rig_state.hpp"
#include "cathlab/rig/box.hpp"
#include "cathlab/rig/link.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/wire/codec.hpp"
#include "cathlab/wire/protocol_version.hpp"
#include "cathlab/wire/sequence.hpp"
#include "cathlab_fw/qemu_bench.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// hang guard only: a healthy run on a loaded 2-core machine produces frames every few ms
constexpr auto kHangGuard = std::chrono::seconds(60);

// frames of one sample period and the wall-clock span they arrived in
struct Throughput {
  std::size_t frames{0};
  Clock::time_point first{}, last{};
  void add(Clock::time_point t) {
    if (frames++ == 0) first = t;
    last = t;
  }
  double per_s() const {
    return frames > 1 ? static_cast<double>(frames - 1) / std::chrono::duration<double>(last - first).count() : 0.0;
  }
};

// ---- host side of the protocol ----
using cathlab::rig::Link;
using cathlab::rig::RigSample;

std::vector<std::uint8_t> framed(const cathlab_rig_HostCommand& c) {
  std::uint8_t buf[cathlab::wire::kMaxHostFrameBytes];
  const auto n = cathlab::wire::encode_host_command(c, buf, sizeof buf);
  return {buf, buf + n};
}
cathlab_rig_HostCommand cmd(pb_size_t tag) {
  cathlab_rig_HostCommand c = cathlab_rig_HostCommand_init_zero;
  c.which_body = tag;
  return c;
}
cathlab_rig_HostCommand rate(std::uint32_t hz) {
  auto c = cmd(cathlab_rig_HostCommand_set_rate_tag);
  c.body.set_rate.rate_hz = hz;
  return c;
}

struct Segment {
  std::int32_t ins, tw;
  std::uint32_t samples, inputs;
};

// position after each tick, as the bench source defines it (bench_encoder.hpp)
struct Expected {
  std::vector<std::int64_t> pos[2];
  std::vector<std::int64_t> index[2];   // last multiple of cpr stepped onto (latched counts)
  std::vector<bool> index_event[2];     // a crossing happened on this tick
  std::vector<std::uint32_t> inputs;    // raw pedal levels on this tick
  std::vector<std::size_t> seg_start;   // tick index where each segment starts
};

std::int64_t floor_div(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

Expected expand(const std::vector<Segment>& segs, const std::uint32_t cpr[2]) {
  Expected e;
  std::int64_t p[2] = {0, 0}, idx[2] = {0, 0};
  for (const auto& s : segs) {
    const std::uint32_t n = s.samples == 0 ? 1 : s.samples;
    const std::int64_t start[2] = {p[0], p[1]};
    const std::int64_t d[2] = {s.ins, s.tw};
    e.seg_start.push_back(e.inputs.size());
    for (std::uint32_t k = 1; k <= n; ++k) {
      for (int a = 0; a < 2; ++a) {
        const std::int64_t np = start[a] + d[a] * k / n;
        bool ev = false;
        if (cpr[a] != 0 && np != p[a]) {
          const std::int64_t c = cpr[a];
          const std::int64_t m = np > p[a] ? floor_div(np, c) * c : -floor_div(-np, c) * c;
          if ((np > p[a] && m > p[a]) || (np < p[a] && m < p[a])) {
            idx[a] = m;
            ev = true;
          }
        }
        p[a] = np;
        e.pos[a].push_back(p[a]);
        e.index[a].push_back(idx[a]);
        e.index_event[a].push_back(ev);
      }
      e.inputs.push_back(s.inputs);
    }
  }
  return e;
}

}  // namespace

TEST(QemuBench, TrajectoryStreamsExactlyThroughQemuAndPty) {
  const auto t_begin = Clock::now();
  cathlab::fw::QemuBench qemu;
  cathlab::fw::QemuBenchConfig qc;
  qc.qemu = QEMU_SYSTEM_ARM;
  qc.image = CATHLAB_QEMU_IMAGE;
  std::string err;
  ASSERT_TRUE(qemu.start(qc, err)) << err;
  const std::string pty = qemu.pty_path();

  // 1. connect with the rig link: it opens the pty with PosixPort, sends 0x00 + request_info
  // until a DeviceInfo arrives (qemu forwards the pty only once it notices the open), checks the
  // protocol version and starts the stream at the device's own rate. The stall limits are the
  // link's defaults; reconnecting would flush bytes in flight (a seq gap here), so only a stall
  // far longer than the test may reopen the port.
  cathlab::rig::LinkConfig lc;
  lc.open = [pty] { return std::make_unique<cathlab::rig::PosixPort>(pty); };
  lc.rate_hz = 0;
  lc.handshake_timeout_ms = 200;
  lc.handshake_attempts = 50;
  lc.stall_reconnect_ms = 600000;
  lc.queue_capacity = 1u << 16;
  Link link(lc);
  link.start();
  while (!link.stats().have_info && Clock::now() - t_begin < kHangGuard) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_EQ(qemu.exited(), -1) << "qemu ended during connect";
  }
  const cathlab::rig::LinkStats st0 = link.stats();
  ASSERT_TRUE(st0.have_info) << "no DeviceInfo from the bench image: " << st0.last_error;
  const auto info = st0.info;
  EXPECT_STREQ(info.board_id, bench_info::kBoardId);
  EXPECT_EQ(info.protocol_version, cathlab::wire::kProtocolVersion);
  EXPECT_EQ(info.max_rate_hz, 4000u);
  // the mechanics the host computes its nominal scales from: the bench board's, which are the box's
  EXPECT_EQ(info.insertion_counts_per_rev, bench_info::kInsertionCountsPerRev);
  EXPECT_EQ(info.twist_counts_per_rev, bench_info::kTwistCountsPerRev);
  EXPECT_EQ(info.insertion_wheel_diameter_um, bench_info::kInsertionWheelDiameterUm);
  EXPECT_EQ(info.twist_sleeve_teeth, bench_info::kTwistSleeveTeeth);
  EXPECT_EQ(info.twist_encoder_teeth, bench_info::kTwistEncoderTeeth);
  EXPECT_EQ(info.insertion_wheel_diameter_um, cathlab::rig::box::kInsertionWheelDiameterUm);
  EXPECT_EQ(info.twist_sleeve_teeth, cathlab::rig::box::kTwistSleeveTeeth);
  EXPECT_EQ(info.twist_encoder_teeth, cathlab::rig::box::kTwistEncoderTeeth);
  const std::uint32_t cpr[2] = {info.insertion_counts_per_rev, info.twist_counts_per_rev};
  ASSERT_GT(cpr[0], 0u);
  const auto t_connected = Clock::now();
  // a second writer on the line, for the garbage (the link owns the reading side)
  cathlab::rig::PosixPort noise(pty);

  // 2. the trajectory: 15 segments (the bench FIFO holds 16), ~14 800 ticks, speeds up to
  // 12 000 counts/tick (below the 2^14 plausibility limit of the 16-bit bench counter), so the
  // insertion axis wraps the 16-bit counter ~200 times in each direction
  const std::uint32_t F = cathlab_rig_InputBit_INPUT_PEDAL_FLUORO, C = cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST;
  const std::vector<Segment> segs = {
      {3000, -500, 300, 0},          {0, 0, 200, F},
      {2400000, 409600, 1000, F},    {-12000000, -1228800, 1000, 0},   // 12 000 counts/tick back
      {9600000, 40960, 2000, C},     {7, -3, 1, C | F},                // single-tick step
      {-1, 1, 0, C | F},             {123457, -98765, 777, 0},
      {-6000000, 1000000, 2000, F},  {5999999, -999999, 3000, 0},
      {1, 1, 100, C},                {-150000, 0, 1500, 0},
      {150000, 0, 1500, F},          {0, -2, 2, 0},
      {0, 0, 1419, 0}};
  const Expected exp = expand(segs, cpr);
  const std::size_t ticks = exp.inputs.size();

  // clear_status, zero, 1 kHz, the trajectory, through the link (in order, behind its
  // start_stream). Bytes the host wrote while qemu was still starting reach a USART that is not
  // enabled yet and are dropped (qemu's model does that, like a real UART before init), so early
  // frames may correctly carry COMMAND_REJECTED; clear_status removes it before the first
  // segment is queued. The bench source moves only while streaming and the stream is already
  // running, so the trajectory starts at the first frame whose counts move: frame m0 + j shows
  // the trajectory after j + 1 ticks, and every frame before m0 shows it standing at 0.
  link.send(cmd(cathlab_rig_HostCommand_clear_status_tag));
  {
    auto z = cmd(cathlab_rig_HostCommand_zero_tag);
    z.body.zero.axis = cathlab_rig_Axis_AXIS_BOTH;
    link.send(z);
  }
  link.send(rate(1000));
  for (const auto& sg : segs) link.bench_motion(sg.ins, sg.tw, sg.samples, sg.inputs);

  // 3. stream: 1 kHz for 400 frames of the trajectory, 4 kHz, garbage at 1500, clear_status at
  // 3000, 100 Hz for the last 200 frames
  const std::size_t kTo4k = 400, kGarbage = 1500, kClear = 3000, kTo100 = ticks - 200;
  bool sent_4k = false, sent_garbage = false, sent_clear = false, sent_100 = false;
  std::size_t garbage_at = 0, clear_at = 0;  // frame index (of all frames) when sent
  Throughput at_1k, at_4k;
  auto last_frame_at = Clock::now();
  std::mt19937 rng(9);
  std::vector<RigSample> frames;
  std::size_t m0 = 0;  // first frame of the trajectory (0 until found)
  bool have_m0 = false;
  auto traj_frames = [&] { return have_m0 ? frames.size() - m0 : 0; };
  // the rate change to 100 Hz lands after however many frames were in flight in the pty, so
  // the stream is read until 30 frames at 100 Hz arrived (past the trajectory the counts hold)
  std::size_t n100 = 0;
  while (traj_frames() < ticks || n100 < 30) {
    RigSample smp;
    bool any = false;
    while (link.pop(smp)) {
      any = true;
      frames.push_back(smp);
      if (!have_m0 && (smp.insertion.raw != 0 || smp.twist.raw != 0)) {
        have_m0 = true;
        m0 = frames.size() - 1;
      }
      const auto now = Clock::now();
      last_frame_at = now;
      if (smp.sample_period_us == 1000) at_1k.add(now);
      if (smp.sample_period_us == 250) at_4k.add(now);
      if (smp.sample_period_us == 10000) ++n100;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ASSERT_EQ(qemu.exited(), -1) << "qemu ended mid-stream (fault -> semihosting exit)";
    ASSERT_LT(Clock::now() - last_frame_at, kHangGuard)
        << "hang guard: no frame for 60 s after " << frames.size() << " frames (" << traj_frames() << " of " << ticks
        << " of the trajectory): " << link.stats().last_error;
    if (!have_m0) {
      ASSERT_LT(frames.size(), 3000u) << "the trajectory never started";
    }
    const std::size_t tf = traj_frames();
    if (!sent_4k && tf >= kTo4k) { link.send(rate(4000)); sent_4k = true; }
    if (!sent_garbage && tf >= kGarbage) {
      std::vector<std::uint8_t> junk;
      for (int i = 0; i < 200; ++i) junk.push_back(static_cast<std::uint8_t>(rng()));
      junk.push_back(0);
      auto f = framed(rate(100));
      junk.insert(junk.end(), f.begin(), f.begin() + static_cast<long>(f.size() / 2));  // truncated set_rate
      junk.push_back(0);
      ASSERT_EQ(noise.write(junk.data(), junk.size(), 1000).status, cathlab::rig::IoStatus::kOk) << noise.last_error();
      garbage_at = frames.size();
      sent_garbage = true;
    }
    if (!sent_clear && tf >= kClear) { link.send(cmd(cathlab_rig_HostCommand_clear_status_tag)); clear_at = frames.size(); sent_clear = true; }
    if (!sent_100 && tf >= kTo100) { link.send(rate(100)); sent_100 = true; }
  }
  const cathlab::rig::LinkStats st = link.stats();
  link.stop();  // sends stop_stream
  ASSERT_EQ(qemu.exited(), -1) << "qemu ended";
  qemu.stop();
  const double stream_s = std::chrono::duration<double>(Clock::now() - t_connected).count();
  // the link saw what the device sent: no loss, no bad frame after the join, one connection
  EXPECT_EQ(st.lost, 0u);
  EXPECT_EQ(st.gaps, 0u);
  EXPECT_EQ(st.errors(), 0u);
  EXPECT_EQ(st.connects, 1u);
  EXPECT_EQ(st.restarts, 0u);
  EXPECT_EQ(st.queue_overflows, 0u);

  // 4. every frame
  cathlab::wire::SeqTracker seq;
  std::size_t bad_counts = 0, bad_time = 0, bad_index = 0, bad_inputs = 0;
  std::uint32_t period_prev = 0;
  bool saw_rejected = false;
  std::size_t cleared_at = 0;
  long long max_dev_us = 0;  // largest |dt - period| seen
  for (std::size_t n = 0; n < frames.size(); ++n) {
    const auto& f = frames[n];
    EXPECT_EQ(f.lost_before, 0u) << n;
    EXPECT_EQ(f.epoch, frames.front().epoch) << n;
    const auto ev = seq.on_frame(f.seq);
    ASSERT_TRUE(ev == cathlab::wire::SeqEvent::kFirst || ev == cathlab::wire::SeqEvent::kInOrder)
        << "seq gap/jump at frame " << n << ": seq " << f.seq;
    if (n < m0) {
      // before the trajectory: standing at the origin, no index, no pedals, the boot rate
      if (f.insertion.raw != 0 || f.twist.raw != 0 || f.insertion_index.raw != 0 || f.twist_index.raw != 0 ||
          (f.inputs & 0xFu) != 0 || f.sample_period_us != 1000) {
        if (bad_counts++ < 5) ADD_FAILURE() << "frame " << n << " before the trajectory moved";
      }
      if (n > 0) {
        const std::int64_t dt = static_cast<std::int64_t>(f.t_us - frames[n - 1].t_us);
        if (std::llabs(dt - 1000) > 10 && bad_time++ < 5) ADD_FAILURE() << "frame " << n << ": dt " << dt;
      }
      period_prev = f.sample_period_us;
      continue;
    }
    const std::size_t j = n - m0;                     // trajectory frame
    const std::size_t k = j < ticks ? j : ticks - 1;  // past the end the trajectory holds still
    const bool in_traj = j < ticks;
    // counts: trajectory frame j shows the trajectory after tick j (j + 1 ticks)
    if (f.insertion.raw != static_cast<std::int32_t>(exp.pos[0][k]) ||
        f.twist.raw != static_cast<std::int32_t>(exp.pos[1][k])) {
      if (bad_counts++ < 5)
        ADD_FAILURE() << "frame " << n << ": counts " << f.insertion.raw << "/" << f.twist.raw << ", injected "
                      << exp.pos[0][k] << "/" << exp.pos[1][k];
    }
    // index: latched counts, and the event bit exactly on the crossing tick
    for (int a = 0; a < 2; ++a) {
      const std::int32_t got_idx = a == 0 ? f.insertion_index.raw : f.twist_index.raw;
      const std::uint32_t bit = a == 0 ? cathlab_rig_InputBit_INPUT_INSERTION_INDEX : cathlab_rig_InputBit_INPUT_TWIST_INDEX;
      if (got_idx != static_cast<std::int32_t>(exp.index[a][k]) || ((f.inputs & bit) != 0) != (in_traj && exp.index_event[a][k])) {
        if (bad_index++ < 5) ADD_FAILURE() << "frame " << n << " axis " << a << ": index " << got_idx << " expected " << exp.index[a][k];
      }
    }
    // pedals: the debounce window is at most 20 ticks (5 ms at 4 kHz); past it the level must
    // show, and a change never shows on its own first tick (>= 2 samples)
    const std::uint32_t pedals = f.inputs & (cathlab_rig_InputBit_INPUT_PEDAL_FLUORO | cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);
    bool stable20 = j >= 20;
    for (std::size_t i = k >= 20 ? k - 20 : 0; i <= k && stable20; ++i) stable20 = exp.inputs[i] == exp.inputs[k];
    const std::uint32_t pedals_before = n > 0 ? (frames[n - 1].inputs & 3u) : 0u;
    const bool first_tick_of_change = j > 0 && in_traj && exp.inputs[k] != exp.inputs[k - 1];
    const bool too_early = first_tick_of_change && pedals == exp.inputs[k] && pedals_before != exp.inputs[k];
    if ((stable20 && pedals != exp.inputs[k]) || too_early) {
      if (bad_inputs++ < 5) ADD_FAILURE() << "frame " << n << ": pedals " << pedals << " expected " << exp.inputs[k];
    }
    // time continuity: each frame is one programmed period after the previous one; a dropped
    // tick would show as a whole extra period. Tolerance 10 us: the real target's jitter budget.
    if (n > 0) {
      const std::int64_t dt = static_cast<std::int64_t>(f.t_us - frames[n - 1].t_us);
      max_dev_us = std::max(max_dev_us, std::llabs(dt - static_cast<std::int64_t>(f.sample_period_us)));
      if (std::llabs(dt - static_cast<std::int64_t>(f.sample_period_us)) > 10) {
        if (bad_time++ < 5) ADD_FAILURE() << "frame " << n << ": dt " << dt << " us, period " << f.sample_period_us;
      }
    }
    // periods only ever take the requested values
    EXPECT_TRUE(f.sample_period_us == 1000 || f.sample_period_us == 250 || f.sample_period_us == 10000) << n;
    if (period_prev != 0 && f.sample_period_us != period_prev) {
      const bool ok = (period_prev == 1000 && f.sample_period_us == 250 && j >= kTo4k) ||
                      (period_prev == 250 && f.sample_period_us == 10000 && j >= kTo100);
      EXPECT_TRUE(ok) << "unexpected period change at frame " << n;
    }
    period_prev = f.sample_period_us;
    // status: clean from the trajectory's start until the garbage, COMMAND_REJECTED (only) until
    // clear_status, clean after
    const std::uint32_t rejected = cathlab_rig_StatusBit_STATUS_COMMAND_REJECTED;
    if (n < garbage_at) {
      EXPECT_EQ(f.status, 0u) << n;  // (from m0 on: clear_status went before the first segment)
    }
    if (f.status == rejected) saw_rejected = true;
    EXPECT_TRUE(f.status == 0u || f.status == rejected) << "frame " << n << " status " << f.status;
    // frames already in the pty when clear_status went out still carry the flag; from the
    // first clean one on, all must be clean
    if (n > clear_at && f.status == 0u && cleared_at == 0) cleared_at = n;
    if (cleared_at != 0) {
      EXPECT_EQ(f.status, 0u) << n;
    }
  }
  EXPECT_TRUE(saw_rejected) << "garbage was not flagged";
  EXPECT_NE(cleared_at, 0u) << "clear_status had no effect";
  EXPECT_EQ(bad_counts, 0u);
  EXPECT_EQ(bad_index, 0u);
  EXPECT_EQ(bad_inputs, 0u);
  EXPECT_EQ(bad_time, 0u);
  EXPECT_EQ(frames.back().sample_period_us, 10000u);

  // throughput: a figure of this machine and its load, not a pass/fail criterion
  const double total_s = std::chrono::duration<double>(Clock::now() - t_begin).count();
  std::printf("qemu bench (rig::Link over PosixPort): %zu frames checked (%zu before the trajectory, trajectory %zu ticks); "
              "throughput (qemu + pty, wall clock): 1 kHz phase %zu frames at %.0f frames/s, 4 kHz phase %zu frames at "
              "%.0f frames/s; max |dt - period| %lld us (device time); stream %.2f s, whole test %.2f s\n",
              frames.size(), m0, ticks, at_1k.frames, at_1k.per_s(), at_4k.frames, at_4k.per_s(), max_dev_us, stream_s,
              total_s);
  RecordProperty("frames_per_s_1khz", static_cast<int>(at_1k.per_s()));
  RecordProperty("frames_per_s_4khz", static_cast<int>(at_4k.per_s()));

  // 5. uncalibrated millimetres on this target: what monitor and run show (a RigTracker with no
  // file, following the box), what replay shows (a recording of these frames, read back), and
  // calibrate's nominal scale (nominal_calibration of the DeviceInfo) are one number: π·20 mm
  // per 2000 counts, not the 4096 counts per rev of another box
  const cathlab::rig::Calibration nominal = cathlab::rig::nominal_calibration(info);
  EXPECT_NEAR(nominal.insertion.scale, std::numbers::pi * 20.0 / 2000.0, 1e-15);
  EXPECT_NEAR(nominal.twist.scale, 2.0 * std::numbers::pi / 4096.0, 1e-15);
  cathlab::rig::RigTracker live;
  for (const auto& f : frames) live.apply(f);
  const double counts = static_cast<double>(live.state().insertion_counts);
  ASSERT_NE(counts, 0.0);
  EXPECT_DOUBLE_EQ(live.state().insertion.value, counts * nominal.insertion.scale);
  const std::string rec = ::testing::TempDir() + "qemu_bench.rec";
  {
    cathlab::rig::RecordingWriter w(rec);
    w.device(info);
    for (const auto& f : frames) w.write(f);
    w.flush();
  }
  const auto recording = cathlab::rig::read_recording(rec);
  const auto traj = cathlab::rig::replay(recording.samples, cathlab::rig::nominal_until_connected());
  ASSERT_FALSE(traj.empty());
  EXPECT_DOUBLE_EQ(traj.back().insertion_mm, live.state().insertion.value);
  std::remove(rec.c_str());
}
