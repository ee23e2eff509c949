// a long solver step (16 s seen under load) must not freeze the pedals or the HUD: the rig's
// inputs reach the frame loop on their own path. A test hook blocks the physics thread inside
// its second step; meanwhile the test presses the rig's contrast pedal for 10 frames, then
// unplugs and replugs the rig; the frames must see all of it while the catheter stays on the
// first step, the contrast must be injected, and the session must replay exactly. Everything is
// sequenced on frames, not on time, so a slow machine only makes it take longer.
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/session/session.hpp"
#include "tube_session.hpp"

namespace cathlab::session {
namespace {

// fluoro throughout; 5 mm/s so there is a second step to block in (and a newer target after it)
constexpr const char* kScript = "30 5 0 f\n";
constexpr int kContrastFrames = 10;

// the physics thread is held in a step until released (or 30 s, so a broken test cannot hang)
class Gate {
 public:
  void hold() {
    std::unique_lock<std::mutex> lk(m_);
    held_ = true;
    cv_.wait_for(lk, std::chrono::seconds(30), [&] { return open_; });
    held_ = false;
  }
  void open() {
    std::lock_guard<std::mutex> lk(m_);
    open_ = true;
    cv_.notify_all();
  }
  bool held() {
    std::lock_guard<std::mutex> lk(m_);
    return held_;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool held_ = false, open_ = false;
};

// the frames' view while physics is held: contrast on, then off, then the rig unplugged
// (LOST), then back (SIM); then physics goes on and the run ends 15 frames later
struct Watch {
  enum class Phase { kWaitHold, kWaitInject, kWaitInjectEnd, kWaitLost, kWaitBack, kRunOut } phase = Phase::kWaitHold;
  std::vector<FrameRecord> held;  // frames formed while the physics thread was held
  std::int64_t pressed_at = -1, seen_at = -1, lifted_at = -1, gone_at = -1, released_at = -1;
};

SessionConfig base_config() {
  SessionConfig cfg = testing::tube_session(0.3);
  cfg.fluoro.noise_seed = 3;
  cfg.frames = 300;  // 20 s: a bound only, the watch ends the run
  return cfg;
}

TEST(SessionSlowPhysics, PedalsAndLinkReachFramesWhilePhysicsIsBlocked) {
  SessionConfig cfg = base_config();
  rig::SimRigConfig sc;
  // the replugged rig comes back on a new pty: the host opens a symlink that follows it
  sc.symlink = "/tmp/cathlab_slow_rig_" + std::to_string(::getpid());
  rig::SimRig sim(sc);
  const auto cal = rig::nominal_calibration(sc.device.insertion_counts_per_rev, sc.device.twist_counts_per_rev);
  sim.set_motion(std::make_shared<rig::ScriptMotion>(rig::parse_motion_script(kScript), cal.insertion.scale,
                                                     cal.twist.scale));
  sim.start();
  Gate gate;
  Watch w;
  bool quit = false;
  cfg.before_step = [&](const StepRecord& r) {
    if (r.step == 1) gate.hold();
  };
  cfg.after_frame = [&](const FrameRecord& f) {
    using P = Watch::Phase;
    const bool held = gate.held();
    if (held) w.held.push_back(f);
    switch (w.phase) {
      case P::kWaitHold:
        if (held) {
          sim.set_inputs(cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);  // or-ed with the script's fluoro
          w.pressed_at = f.frame;
          w.phase = P::kWaitInject;
        }
        break;
      case P::kWaitInject:
        if (f.inject) {
          w.seen_at = f.frame;
          w.phase = P::kWaitInjectEnd;
        }
        break;
      case P::kWaitInjectEnd:
        if (w.lifted_at < 0 && f.frame >= w.seen_at + kContrastFrames) {
          sim.set_inputs(0);
          w.lifted_at = f.frame;
        }
        if (w.lifted_at >= 0 && !f.inject) {
          w.gone_at = f.frame;
          sim.unplug(400, false);
          w.phase = P::kWaitLost;
        }
        break;
      case P::kWaitLost: if (f.link == render::LinkStatus::kLost) w.phase = P::kWaitBack; break;
      case P::kWaitBack:
        if (f.link == render::LinkStatus::kSimulated) {
          gate.open();
          w.released_at = f.frame;
          w.phase = P::kRunOut;
        }
        break;
      case P::kRunOut: if (f.frame >= w.released_at + 15) quit = true; break;
    }
  };
  struct Quitter final : FrontEnd {
    bool* quit;
    explicit Quitter(bool* q) : quit(q) {}
    void show(const render::Image&) override {}
    std::vector<UserInput> poll() override {
      if (*quit) return {{Command::kQuit, true}};
      return {};
    }
  } fe(&quit);
  rig::LinkConfig lc;
  lc.open = rig::port_opener({sc.symlink, rig::PortKind::kPosix});
  rig::Link link(lc);
  const SessionResult res = run_live(cfg, link, cal, &fe);
  gate.open();
  sim.stop();

  ASSERT_EQ(w.phase, Watch::Phase::kRunOut) << "the frames never saw the whole sequence while physics was held";
  ASSERT_FALSE(w.held.empty());
  // physics really was stuck: every frame formed meanwhile shows the first step
  for (const auto& f : w.held) EXPECT_EQ(f.step, 0) << "frame " << f.frame;
  int inject = 0, fluoro = 0, lost = 0, sim_ok = 0;
  for (const auto& f : w.held) {
    inject += f.inject ? 1 : 0;
    fluoro += f.fluoro ? 1 : 0;
    lost += f.link == render::LinkStatus::kLost ? 1 : 0;
    sim_ok += f.link == render::LinkStatus::kSimulated ? 1 : 0;
  }
  EXPECT_GT(inject, 0);
  EXPECT_GT(fluoro, inject);
  EXPECT_GT(lost, 0);
  EXPECT_GT(sim_ok, 0);
  // the press and the release were both seen while physics was held (the watch only moves on
  // while it is), and each pedal change reached the frames within 3 frames of the rig sample that
  // carried it (the rig thread naps 1 ms; 3 frames = 200 ms of a loaded machine's scheduling).
  // From the test's command to the frame also counts the simulated device and the link reader,
  // both starved at times under load (1-10 frames seen at load average 11): printed, not asserted.
  EXPECT_GT(w.seen_at, w.pressed_at);
  EXPECT_GT(w.gone_at, w.lifted_at);
  EXPECT_LE(res.metrics.pedal_frames_max, 3);
  EXPECT_GE(res.metrics.pedal_ms.n, 2);
  // the contrast was injected: render's transport integrates the rate from the first frame with
  // the pedal down to the first with it up (no lost link in between)
  const FrameRecord* on = nullptr;
  const FrameRecord* off = nullptr;
  for (const auto& f : res.log.frames) {
    if (!on && f.inject) on = &f;
    else if (on && !off && !f.inject) off = &f;
  }
  ASSERT_TRUE(on && off);
  const auto& cp = cfg.fluoro.contrast;
  const double want_ml = std::min(cp.injection_rate_m3_s * (off->t_s - on->t_s), cp.bolus_volume_m3) * 1e6;
  EXPECT_GE(want_ml, 15e-6 * kContrastFrames / cfg.frame_hz * 1e6 - 1e-9);  // >= 10 frame periods at 15 mL/s
  EXPECT_NEAR(res.metrics.contrast_used_ml, want_ml, 1e-9);
  // after the release the solver took the newest target, not the queue of what it missed: the
  // rig moved at 5 mm/s for > 1 s while it was held (10 frames of contrast and a 0.4 s outage,
  // whose motion is not seen)
  ASSERT_GE(res.log.steps.size(), 3u);
  EXPECT_GT(res.log.steps[2].target_inserted_m - res.log.steps[1].target_inserted_m, 2e-3);

  // replay: the same trajectory and the same pedals, so the same contrast and fluoro time
  SessionConfig rc = base_config();
  const SessionResult rep = run_replay(res.log, rc);
  EXPECT_TRUE(rep.replay_matched) << "first mismatch at step " << rep.replay_first_mismatch;
  EXPECT_EQ(rep.metrics.contrast_used_ml, res.metrics.contrast_used_ml);
  EXPECT_EQ(rep.metrics.fluoro_time_s, res.metrics.fluoro_time_s);
  std::printf("[slow physics] t_s press %.3f seen %.3f lift %.3f gone %.3f\n", res.log.frames[w.pressed_at].t_s,
              res.log.frames[w.seen_at].t_s, res.log.frames[w.lifted_at].t_s, res.log.frames[w.gone_at].t_s);
  std::printf("[slow physics] %zu frames while held; press seen %lld frames after the command, release %lld; pedal "
              "latency p50 %.1f max %.1f ms (%lld frames late max); contrast %.2f mL\n",
              w.held.size(), static_cast<long long>(w.seen_at - w.pressed_at),
              static_cast<long long>(w.gone_at - w.lifted_at), res.metrics.pedal_ms.p50, res.metrics.pedal_ms.max,
              static_cast<long long>(res.metrics.pedal_frames_max), res.metrics.contrast_used_ml);
}

}  // namespace
}  // namespace cathlab::session
