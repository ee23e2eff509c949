// fault-injection soak: 10^6 frames, 1 % corrupted, 0.1 % dropped, through a pty and the full
// link. Zero wrong frames accepted; every gap counted. (CATHLAB_WIRE_SOAK_FRAMES overrides the
// size; `cathlab soak --wire --frames N` runs longer soaks.)
#include "cathlab/soak/wire_soak.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace cathlab::soak {
namespace {

TEST(WireSoak, MillionFramesOnePercentCorruptNoWrongFrameEveryGapCounted) {
  WireSoakConfig cfg;
  cfg.timeout_s = 60;
  if (const char* n = std::getenv("CATHLAB_WIRE_SOAK_FRAMES")) cfg.frames = std::strtoull(n, nullptr, 10);
  const WireSoakResult r = run_wire_soak(cfg);
  ASSERT_TRUE(r.completed) << r.error;
  std::printf("soak: %llu frames in %.2f s: %llu dropped, %llu corrupted, %llu accepted, %llu wrong, "
              "%llu missing in %llu runs (%llu collateral), link lost %llu in %llu gaps, %llu errors\n",
              static_cast<unsigned long long>(cfg.frames), r.seconds, static_cast<unsigned long long>(r.dropped),
              static_cast<unsigned long long>(r.corrupted), static_cast<unsigned long long>(r.accepted),
              static_cast<unsigned long long>(r.wrong), static_cast<unsigned long long>(r.missing),
              static_cast<unsigned long long>(r.missing_runs), static_cast<unsigned long long>(r.collateral),
              static_cast<unsigned long long>(r.link_lost), static_cast<unsigned long long>(r.link_gaps),
              static_cast<unsigned long long>(r.link_errors));
  // the injected rates came out near their targets (binomial, ±6 sigma)
  const double n = static_cast<double>(cfg.frames);
  EXPECT_NEAR(static_cast<double>(r.corrupted), 0.01 * n, 6.0 * std::sqrt(0.01 * n));
  EXPECT_NEAR(static_cast<double>(r.dropped), 0.001 * n, 6.0 * std::sqrt(0.001 * n) + 1.0);
  EXPECT_EQ(r.wrong, 0u);
  EXPECT_EQ(r.corrupted_accepted, 0u);
  EXPECT_TRUE(r.gaps_exact()) << "link lost " << r.link_lost << " in " << r.link_gaps << " gaps, consumer saw "
                              << r.missing << " in " << r.missing_runs;
  // every fault is visible: dropped and corrupted frames are all missing, and a corrupted frame
  // can take at most one intact neighbour with it (its delimiter hit)
  EXPECT_GE(r.missing, r.dropped + r.corrupted);
  EXPECT_LE(r.collateral, r.corrupted);
  // each rejected stretch of bytes covers at most two frames (one corrupted + its neighbour)
  EXPECT_GE(2 * r.link_errors, r.missing - r.dropped);
  EXPECT_EQ(r.queue_overflows, 0u);
}

}  // namespace
}  // namespace cathlab::soak
