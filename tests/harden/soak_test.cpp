// soak tests: the CI-sized run of `cathlab soak` (60 s; CATHLAB_SOAK_SECONDS to change) and
// 100 unplug / replug cycles against the simulated rig. Functional checks only (no timing
// asserts): the host state is exactly the rig's at every step and at the end, faults really
// happened and were all counted, the catheter stays inside the wall, memory does not grow
// with the frame count. Figures (step-time percentiles, reconnect times) go to stdout.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "cathlab/soak/soak.hpp"

namespace cathlab::soak {
namespace {

double env_or(const char* name, double v) {
  const char* e = std::getenv(name);
  return e ? std::atof(e) : v;
}

TEST(Soak, FaultsNeverCorruptTheHostState) {
  SoakConfig c;
  c.seconds = env_or("CATHLAB_SOAK_SECONDS", 60.0);
  c.fault_interval_s = 4.0;
  const SoakResult r = run_app_soak(c);
  ASSERT_EQ(r.error, "");
  std::printf("[soak] %.1f s: device %llu frames (%llu dropped, %llu corrupted, %llu unplugs); host %llu frames, "
              "%llu lost in %llu gaps, %llu errors, %llu connects\n",
              r.seconds, (unsigned long long)r.device_frames, (unsigned long long)r.dropped,
              (unsigned long long)r.corrupted, (unsigned long long)r.unplugs, (unsigned long long)r.host_frames,
              (unsigned long long)r.lost, (unsigned long long)r.gaps, (unsigned long long)r.link_errors,
              (unsigned long long)r.connects);
  std::printf("[soak] step p50 %.3f p99 %.3f max %.3f ms; nav p50 %.3f p99 %.3f max %.3f ms; RSS %.1f -> %.1f MB\n",
              r.step_ms.p50, r.step_ms.p99, r.step_ms.max, r.nav_ms.p50, r.nav_ms.p99, r.nav_ms.max,
              r.rss.front().rss_mb, r.rss.back().rss_mb);
  EXPECT_EQ(r.state_mismatch, 0);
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
  // the loop keeps up with 4 kHz (under ASan a nav step can take 0.6 s and the queue of 8192
  // samples overflows; harmless for the state, which each sample carries in full, and counted)
  EXPECT_EQ(r.queue_overflows, 0u);
#endif
  EXPECT_LE(r.max_penetration_mm, 0.1);
  // memory: after the first RSS sample (the engine and buffers exist then) it must not grow
  // with the frames; 4 MB is what 16 bytes leaked per frame would cost in 60 s at 4 kHz
  ASSERT_GE(r.rss.size(), 2u);
#if !defined(__SANITIZE_ADDRESS__)  // ASan's quarantine holds freed memory: RSS grows by design
  EXPECT_LT(r.rss.back().rss_mb - r.rss[1 < r.rss.size() - 1 ? 1 : 0].rss_mb, 4.0);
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

}  // namespace
}  // namespace cathlab::soak
