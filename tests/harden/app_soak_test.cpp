// soak tests: the CI-sized run of `cathlab soak` (24 s of the trainer's session against the
// simulated rig at 4 kHz with 15 rounds of faults, as many as `cathlab soak`'s 60 s at its 4 s
// interval; CATHLAB_SOAK_SECONDS to change the length, the rounds scale with it) and 100 unplug / replug
// cycles. Functional checks only (no timing asserts): the host state is exactly the rig's at
// every rig update and at the end, the engine solved for it, faults really happened and were
// all counted, the pedals reached the frames, the catheter stays inside the wall, memory does
// not grow beyond the session log. Figures (step-time percentiles, reconnect times) go to stdout.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "cathlab/rig/link.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/sim_rig.hpp"

#include "cathlab/soak/app_soak.hpp"

namespace cathlab::soak {
namespace {

double env_or(const char* name, double v) {
  const char* e = std::getenv(name);
  return e ? std::atof(e) : v;
}

TEST(Soak, FaultsNeverCorruptTheHostState) {
  AppSoakConfig c;
  c.seconds = env_or("CATHLAB_SOAK_SECONDS", 24.0);
  // 15 rounds whatever the length: a stall, garbage and an unplug (with and without a power
  // cycle) each come round several times; the wall-clock length only adds more of the same
  constexpr double kFaultRounds = 15.0;
  c.fault_interval_s = std::max(0.5, c.seconds / kFaultRounds);
  c.rss_interval_s = std::max(1.0, c.seconds / 6.0);
#if defined(__SANITIZE_ADDRESS__)
  c.image_px = 256;  // a 512 px frame under ASan costs a good part of the 67 ms frame period
#endif
  const AppSoakResult r = run_app_soak(c);
  ASSERT_EQ(r.error, "");
  std::printf("[soak] %.1f s: device %llu frames (%llu dropped, %llu corrupted, %llu unplugs); host %llu frames, "
              "%llu lost in %llu gaps, %llu errors, %llu connects\n",
              r.seconds, (unsigned long long)r.device_frames, (unsigned long long)r.dropped,
              (unsigned long long)r.corrupted, (unsigned long long)r.unplugs, (unsigned long long)r.host_frames,
              (unsigned long long)r.lost, (unsigned long long)r.gaps, (unsigned long long)r.link_errors,
              (unsigned long long)r.connects);
  std::printf("[soak] session %llu frames (gap max %.0f ms), %llu steps; step p50 %.3f p99 %.3f max %.3f ms; image p50 "
              "%.2f p99 %.2f ms; pedal->frame max %.1f ms; contrast %.1f mL; RSS %.1f -> %.1f MB (log %.1f MB)\n",
              (unsigned long long)r.frames, r.frame_gap_max_ms, (unsigned long long)r.steps, r.step_ms.p50, r.step_ms.p99,
              r.step_ms.max, r.render_ms.p50, r.render_ms.p99, r.pedal_ms.max, r.contrast_ml, r.rss.front().rss_mb,
              r.rss.back().rss_mb, r.log_mb);
  EXPECT_EQ(r.state_mismatch, 0);
  EXPECT_TRUE(r.target_matches_state);
  // the session ran: frames at 15 Hz for the whole run (half of them is far below any load seen),
  // the engine stepped, the pedals reached the frames and contrast went in
  EXPECT_GT(r.frames, static_cast<std::uint64_t>(c.seconds * 15.0 / 2));
  EXPECT_GT(r.steps, 0u);
  if (c.seconds >= 10.0) {
    EXPECT_GT(r.inject_frames, 0u);
    EXPECT_GT(r.contrast_ml, 0.0);
  }
  // the faults happened and the link saw them
  EXPECT_GT(r.dropped, 0u);
  EXPECT_GT(r.corrupted, 0u);
  EXPECT_GT(r.crc_errors + r.link_errors, 0u);
  EXPECT_GE(r.gaps, 1u);
  const auto fault_rounds = static_cast<std::uint64_t>(c.seconds / c.fault_interval_s);
  if (fault_rounds >= 4) {
    EXPECT_GE(r.unplugs, 1u);
    EXPECT_GE(r.connects, r.unplugs + 1);
  }
  // a corrupted frame is never taken for a good one: every one the host accepted is counted
  EXPECT_LE(r.host_frames, r.sent);
#if !defined(__SANITIZE_ADDRESS__)
  // the session's rig thread keeps up with 4 kHz whatever the solver does (8192 samples = 2 s
  // of queue; under ASan a starved thread may still overflow it: harmless for the state,
  // which each sample carries in full, and counted)
  EXPECT_EQ(r.queue_overflows, 0u);
#endif
  EXPECT_LE(r.max_penetration_mm, 0.1);
  // memory: after the first RSS sample (the engine and buffers exist then) it may grow by the
  // session log (every step and frame, kept for the replay, by design) and no more than 16
  // bytes per rig sample would leak (1.5 MB in 24 s at 4 kHz)
  ASSERT_GE(r.rss.size(), 2u);
#if !defined(__SANITIZE_ADDRESS__)  // ASan's quarantine holds freed memory: RSS grows by design
  const double leak_bound_mb = 16.0 * c.rate_hz * c.seconds / 1e6;
  EXPECT_LT(r.rss.back().rss_mb - r.rss[1 < r.rss.size() - 1 ? 1 : 0].rss_mb, leak_bound_mb + r.log_mb);
#endif
}

TEST(Soak, UnplugReplugCyclesReconnectWithoutAJump) {
  UnplugConfig u;
  u.cycles = static_cast<int>(env_or("CATHLAB_UNPLUG_CYCLES", 100));
  const UnplugResult r = run_unplug_cycles(u);
  ASSERT_EQ(r.error, "");
  std::printf("[unplug] %d cycles: reconnect p50 %.1f p99 %.1f max %.1f ms, %d state jumps\n", r.cycles,
              r.reconnect_ms.p50, r.reconnect_ms.p99, r.reconnect_ms.max, r.state_jumps);
  EXPECT_EQ(r.cycles, u.cycles);
  EXPECT_EQ(r.state_jumps, 0);
  EXPECT_EQ(r.max_state_error_counts, 0);
  EXPECT_EQ(r.connects, static_cast<std::uint64_t>(u.cycles) + 1);
}

// several simulated rigs in one process, constructed, reset (power cycles) and replugged at once
// on their own threads, as a bench with two rigs or a test suite does. The firmware once kept a
// process-wide pointer to its App for the tick interrupt, written at every boot: a data race
// here (the board now hands the App to its tick handler as a context pointer, so there is no
// such global; under a -fsanitize=thread build this test is the race detector's witness);
// every rig boots and streams on its own
TEST(Soak, SeveralSimulatedRigsBootAtOnce) {
  constexpr int kRigs = 4, kBoots = 20;
  std::vector<std::unique_ptr<rig::SimRig>> rigs(kRigs);
  std::vector<std::thread> threads;
  for (int i = 0; i < kRigs; ++i)
    threads.emplace_back([&rigs, i] {
      rig::SimRigConfig c;
      c.device.device_uid = 100 + static_cast<std::uint32_t>(i);
      rigs[i] = std::make_unique<rig::SimRig>(c);
      rigs[i]->start();
      for (int k = 0; k < kBoots; ++k) {
        rigs[i]->reset_device();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  for (auto& t : threads) t.join();
  // each rig's own firmware answers on its own port: its uid, and a stream of frames
  for (int i = 0; i < kRigs; ++i) {
    rig::LinkConfig lc;
    lc.open = rig::port_opener({rigs[i]->port_path(), rig::PortKind::kPosix});
    rig::Link link(lc);
    link.start();
    rig::RigSample sample;
    std::uint64_t got = 0;
    for (int k = 0; k < 5000 && got < 20; ++k) {
      while (link.pop(sample)) ++got;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const rig::LinkStats st = link.stats();
    link.stop();
    rigs[i]->stop();
    EXPECT_GE(got, 20u) << "rig " << i << ": " << st.last_error;
    ASSERT_TRUE(st.have_info) << "rig " << i;
    EXPECT_EQ(st.info.device_uid, 100u + static_cast<std::uint32_t>(i));
  }
}

}  // namespace
}  // namespace cathlab::soak
