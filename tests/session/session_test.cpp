// end to end: a simulated rig on a real pty -> rig Link -> session (headless) -> frames; the
// engine's tip follows the injected motion, and the log replays bit for bit.
#include "cathlab/session/session.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cathlab/rig/status_text.hpp"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "cathlab/nav/engine.hpp"
#include "cathlab/render_io/png.hpp"
#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "tube_session.hpp"

namespace cathlab::session {
namespace {

namespace fs = std::filesystem;

// push 15 mm/s for 1 s, twist 30 deg/s for 0.5 s, all under the fluoro pedal, then pedal up
constexpr const char* kScript =
    "0.2 0 0 f\n"
    "1.0 15 0 f\n"
    "0.5 0 30 f\n"
    "0.4 0 0 -\n";
constexpr double kPushMm = 15.0;
constexpr double kTwistRad = 15.0 * std::numbers::pi / 180.0;

struct LiveRun {
  SessionConfig cfg;
  SessionResult res;
  rig::Calibration cal;
};

// one live session on the straight tube with a straight catheter: a push moves the tip by
// exactly the pushed length (the rod is inextensible to ~1e-8 at these loads)
LiveRun live_run(const std::string& out_dir) {
  LiveRun r;
  r.cfg.scene = "builtin:straight_tube";
  r.cfg.catheters = {"straight", "vertebral"};
  r.cfg.catheter_length_m = 0.4;
  r.cfg.width = r.cfg.height = 96;
  r.cfg.fluoro.noise_seed = 7;
  r.cfg.out_dir = out_dir;
  r.cfg.png_every = 5;
  r.cfg.keep_every_png = true;  // every file is checked below
  rig::SimRigConfig sc;
  rig::SimRig sim(sc);
  r.cal = rig::nominal_calibration(sc.device.insertion_counts_per_rev, sc.device.twist_counts_per_rev);
  auto motion = std::make_shared<rig::ScriptMotion>(rig::parse_motion_script(kScript), r.cal.insertion.scale,
                                                    r.cal.twist.scale);
  // the script plus 0.6 s for the last samples to arrive and be solved
  r.cfg.frames = static_cast<std::int64_t>((motion->duration_s() + 0.6) * r.cfg.frame_hz);
  sim.set_motion(motion);
  sim.start();
  rig::LinkConfig lc;
  lc.open = rig::port_opener({sim.port_path(), rig::PortKind::kPosix});
  rig::Link link(lc);
  r.res = run_live(r.cfg, link, r.cal);
  sim.stop();
  return r;
}

class SessionE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("cathlab_session_e2e_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    run_ = new LiveRun(live_run((dir_ / "live").string()));
  }
  static void TearDownTestSuite() {
    delete run_;
    fs::remove_all(dir_);
  }
  static fs::path dir_;
  static LiveRun* run_;
};
fs::path SessionE2E::dir_;
LiveRun* SessionE2E::run_ = nullptr;

TEST_F(SessionE2E, FramesSummaryAndLogAreWritten) {
  const auto& res = run_->res;
  const auto& cfg = run_->cfg;
  EXPECT_EQ(res.metrics.frames, cfg.frames);
  const std::int64_t pngs = (cfg.frames + cfg.png_every - 1) / cfg.png_every;
  EXPECT_EQ(res.metrics.pngs, pngs);
  for (std::int64_t k = 0; k < cfg.frames; k += cfg.png_every) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(k));
    const auto img = render_io::read_png((dir_ / "live" / name).string());
    EXPECT_EQ(img.width, cfg.width);
  }
  EXPECT_TRUE(fs::exists(res.summary_path));
  EXPECT_TRUE(fs::exists(res.log_path));
  // the device's sticky status, in words, in the summary: a clean simulated rig reads "ok"
  {
    std::ifstream is(res.summary_path);
    const auto j = nlohmann::json::parse(is);
    ASSERT_TRUE(j.contains("rig_status"));
    EXPECT_EQ(j["rig_status"]["bits"], res.metrics.rig_status_seen);
    EXPECT_EQ(j["rig_status"]["words"], rig::describe_status(res.metrics.rig_status_seen));
    EXPECT_EQ(res.metrics.rig_status_seen, 0u);
  }
  EXPECT_GT(res.metrics.link.frames, 1000u);  // 1 kHz for > 2 s
  EXPECT_EQ(res.metrics.link.errors(), 0u);
  EXPECT_EQ(res.metrics.link.lost, 0u);
  // the pedal: live frames while 'f' was held, the last frame (0.6 s after pedal up) held
  int live = 0;
  for (const auto& f : res.log.frames) live += f.fluoro ? 1 : 0;
  EXPECT_GT(live, 0);
  EXPECT_FALSE(res.log.frames.back().fluoro);
  EXPECT_GT(res.metrics.fluoro_time_s, 0.0);
}

TEST_F(SessionE2E, TargetsAreTheInjectedMotion) {
  const auto& steps = run_->res.log.steps;
  ASSERT_GT(steps.size(), 10u);
  const double initial = nav::Settings{}.initial_inserted_m;
  // the last target is the script's total: one count of resolution either way
  const double count_m = run_->cal.insertion.scale * 1e-3, count_rad = run_->cal.twist.scale;
  EXPECT_NEAR(steps.back().target_inserted_m - initial, kPushMm * 1e-3, 1.01 * count_m);
  EXPECT_NEAR(steps.back().target_twist_rad, kTwistRad, 1.01 * count_rad);
  // targets never go backwards during a pure push
  for (std::size_t i = 1; i < steps.size(); ++i) EXPECT_GE(steps[i].target_inserted_m, steps[i - 1].target_inserted_m);
}

TEST_F(SessionE2E, TipMovesAsTheDirectEngineSays) {
  const auto& steps = run_->res.log.steps;
  auto scene = load_scene(run_->cfg.scene);
  nav::Engine e(scene, load_catheter("straight", run_->cfg.catheter_length_m), nav::Settings{});
  const rod::Vec3 tip0 = e.reset().tip_W;
  // the same increments straight into an engine: the same tip, bit for bit, at every step
  for (const auto& s : steps) {
    const auto& rep = e.set_target(s.target_inserted_m, s.target_twist_rad);
    ASSERT_EQ(rep.tip_W, s.tip_W) << "step " << s.step;
  }
  // and the tip advanced along the tube axis by the pushed length
  const rod::Vec3 d = steps.back().tip_W - tip0;
  const double pushed = steps.back().target_inserted_m - nav::Settings{}.initial_inserted_m;
  const rod::Vec3 axis = scene->access.dir_W;
  EXPECT_NEAR(d.dot(axis), pushed, 1e-6);
  EXPECT_LT((d - d.dot(axis) * axis).norm(), 1e-6);
  EXPECT_EQ(run_->res.metrics.tip_vessel, scene->tree.vessel(0).name);
}

TEST_F(SessionE2E, ReplayIsBitExactAndFramesAreIdentical) {
  SessionConfig cfg;
  cfg.out_dir = (dir_ / "replay").string();
  cfg.png_every = run_->cfg.png_every;
  cfg.catheter_length_m = run_->cfg.catheter_length_m;
  cfg.fluoro = run_->cfg.fluoro;
  const SessionLog log = read_log(run_->res.log_path);
  const SessionResult rep = run_replay(log, cfg);
  EXPECT_TRUE(rep.replay_matched) << "first mismatch at step " << rep.replay_first_mismatch;
  EXPECT_EQ(rep.log.trajectory_hash, run_->res.log.trajectory_hash);
  EXPECT_EQ(rep.metrics.steps, run_->res.metrics.steps);
  // the frames: same pixels (same snapshots, same pedals, same noise seed)
  for (const char* name : {"frame_00000.png", "frame_00015.png", "frame_00030.png"}) {
    const auto a = render_io::read_png((dir_ / "live" / name).string());
    const auto b = render_io::read_png((dir_ / "replay" / name).string());
    ASSERT_EQ(a.width, b.width);
    EXPECT_TRUE(a.rgba == b.rgba) << name;
  }
}

TEST_F(SessionE2E, ReplayDetectsATamperedLog) {
  SessionLog log = read_log(run_->res.log_path);
  // one target 1 nm further (a 1-ulp change can round away in the sheath arithmetic): the
  // trajectory, and so the hash, must differ
  auto& s = log.steps[log.steps.size() / 2];
  s.target_inserted_m += 1e-9;
  SessionConfig cfg;
  cfg.catheter_length_m = run_->cfg.catheter_length_m;
  cfg.png_every = 0;
  const SessionResult rep = run_replay(log, cfg);
  EXPECT_FALSE(rep.replay_matched);
  // the verdict names the first step whose tip differs
  EXPECT_EQ(rep.replay_first_mismatch, s.step);
  const std::string v = replay_verdict(rep);
  EXPECT_NE(v.find("first at step " + std::to_string(s.step) + ":"), std::string::npos) << v;
  // only the trajectory line changed: every tip matches, and the verdict says so
  SessionLog hash_only = read_log(run_->res.log_path);
  hash_only.trajectory_hash ^= 1;
  const SessionResult rep2 = run_replay(hash_only, cfg);
  EXPECT_FALSE(rep2.replay_matched);
  EXPECT_EQ(rep2.replay_first_mismatch, -1);
  EXPECT_NE(replay_verdict(rep2).find("trajectory hash does not"), std::string::npos) << replay_verdict(rep2);
}

TEST(SessionConfigTest, BadFieldsAreNamed) {
  SessionConfig c;
  c.frame_hz = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = SessionConfig{};
  c.catheters = {"nope"};
  try {
    validate(c);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos);
  }
  EXPECT_THROW(load_scene("builtin:no_such_scene"), std::exception);
}

}  // namespace
}  // namespace cathlab::session

namespace cathlab::session {
namespace {

namespace fs = std::filesystem;

// the rig is unplugged (and power-cycled) mid-push: the HUD shows the link lost, the catheter
// holds, and when the rig is back the motion continues from the held state without a jump
TEST(SessionLink, UnplugHoldsAndReconnectsWithoutAJump) {
  SessionConfig cfg = testing::tube_session(0.4);
  rig::SimRigConfig sc;
  // the replugged rig comes back on a new pty: the host opens a symlink that follows it
  sc.symlink = (fs::temp_directory_path() / ("cathlab_session_rig_" + std::to_string(::getpid()))).string();
  rig::SimRig sim(sc);
  const auto cal = rig::nominal_calibration(sc.device.insertion_counts_per_rev, sc.device.twist_counts_per_rev);
  // 10 mm/s for 2.5 s; the unplug (0.5 s) takes ~5 mm of it with it
  auto motion = std::make_shared<rig::ScriptMotion>(rig::parse_motion_script("0.2 0 0 f\n2.5 10 0 f\n0.3 0 0 f\n"),
                                                    cal.insertion.scale, cal.twist.scale);
  cfg.frames = static_cast<std::int64_t>((motion->duration_s() + 1.0) * cfg.frame_hz);
  sim.set_motion(motion);
  sim.start();
  rig::LinkConfig lc;
  lc.open = rig::port_opener({sim.port_path(), rig::PortKind::kPosix});
  rig::Link link(lc);
  std::thread pull([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    sim.unplug(500, true);
  });
  const SessionResult res = run_live(cfg, link, cal);
  pull.join();
  sim.stop();
  int lost_frames = 0;
  for (const auto& f : res.log.frames) lost_frames += f.link == render::LinkStatus::kLost ? 1 : 0;
  EXPECT_GT(lost_frames, 0) << "the HUD never showed the link down";
  EXPECT_GE(res.metrics.link.connects, 2u);
  // never a jump: the power-cycled device restarts its counters at 0, so a missed re-zero would
  // step the target back by the whole push so far (>= 6 mm), and applying the motion made while
  // away would step it forward by >= 5 mm (0.5 s at 10 mm/s). Normal steps cover the motion
  // since the last solve: <= 2.3 mm seen under load (a 230 ms solve gap), hence the 4 mm bound.
  const auto& st = res.log.steps;
  double max_forward = 0.0, max_back = 0.0;
  for (std::size_t i = 1; i < st.size(); ++i) {
    const double d = st[i].target_inserted_m - st[i - 1].target_inserted_m;
    max_forward = std::max(max_forward, d);
    max_back = std::max(max_back, -d);
  }
  EXPECT_EQ(max_back, 0.0);
  EXPECT_LT(max_forward, 4e-3);
  // the push went on after the reconnect, short of the full 25 mm by what happened while away
  const double pushed = st.back().target_inserted_m - nav::Settings{}.initial_inserted_m;
  EXPECT_GT(pushed, 10e-3);
  EXPECT_LT(pushed, 25e-3 - 2e-3);
}

}  // namespace
}  // namespace cathlab::session

namespace cathlab::session {
namespace {

// keys from a front end: next catheter at frame 6, reset at frame 20. The engine is rebuilt /
// reset on the physics thread, the log says so, and the whole thing replays bit for bit.
TEST(SessionKeys, CatheterChangeAndResetAreLoggedAndReplay) {
  SessionConfig cfg = testing::tube_session(0.3);
  cfg.catheters = {"straight", "vertebral"};
  rig::SimRigConfig sc;
  rig::SimRig sim(sc);
  const auto cal = rig::nominal_calibration(sc.device.insertion_counts_per_rev, sc.device.twist_counts_per_rev);
  auto motion = std::make_shared<rig::ScriptMotion>(rig::parse_motion_script("0.2 0 0 f\n2.0 10 0 f\n"),
                                                    cal.insertion.scale, cal.twist.scale);
  cfg.frames = static_cast<std::int64_t>((motion->duration_s() + 0.6) * cfg.frame_hz);
  sim.set_motion(motion);
  sim.start();
  rig::LinkConfig lc;
  lc.open = rig::port_opener({sim.port_path(), rig::PortKind::kPosix});
  rig::Link link(lc);
  struct Keys final : FrontEnd {
    int frame = 0;
    void show(const render::Image&) override {}
    std::vector<UserInput> poll() override {
      ++frame;
      if (frame == 6) return {{Command::kNextCatheter, true}};
      if (frame == 20) return {{Command::kReset, true}};
      return {};
    }
  } keys;
  const SessionResult res = run_live(cfg, link, cal, &keys);
  sim.stop();
  const auto& st = res.log.steps;
  ASSERT_FALSE(st.empty());
  EXPECT_EQ(st.front().catheter, 0);
  EXPECT_EQ(st.back().catheter, 1);
  int resets = 0;
  for (std::size_t i = 1; i < st.size(); ++i) {
    if (!st[i].reset) continue;
    ++resets;
    // after a reset the catheter is back at the sheath: the rig's position there is the new zero
    EXPECT_NEAR(st[i].target_inserted_m, nav::Settings{}.initial_inserted_m, 1e-3);
  }
  EXPECT_EQ(resets, 2);  // the change (a rebuild) and the reset
  const SessionResult rep = run_replay(res.log, cfg);
  EXPECT_TRUE(rep.replay_matched) << "first mismatch at step " << rep.replay_first_mismatch;
  EXPECT_EQ(rep.log.trajectory_hash, res.log.trajectory_hash);
}

// friction is part of the physics a log replays: a run with it replays bit for bit, the same
// log replayed frictionless does not, and the summary reports the hand's push force
TEST(SessionFriction, LogCarriesFrictionAndTheSummaryThePushForce) {
  SessionLog log;
  log.scene = "builtin:straight_tube";
  log.catheters = {"vertebral"};
  log.width = log.height = 32;
  log.wall_friction = 0.2;
  for (int i = 0; i < 60; ++i) {
    StepRecord s;
    s.step = i;
    s.reset = i == 0;
    s.target_inserted_m = 0.05 + 1e-3 * std::min(i, 50);  // 50 mm of push, then twists
    s.target_twist_rad = 0.1 * std::max(0, i - 50);
    log.steps.push_back(s);
  }
  SessionConfig cfg = testing::tube_session(0.4);
  const SessionResult first = run_replay(log, cfg);  // the synthetic log has no tips yet
  const SessionResult again = run_replay(first.log, cfg);
  EXPECT_TRUE(again.replay_matched) << "first mismatch at step " << again.replay_first_mismatch;
  SessionLog frictionless = first.log;
  frictionless.wall_friction = 0.0;
  const SessionResult other = run_replay(frictionless, cfg);
  EXPECT_FALSE(other.replay_matched);
  // the vertebral head leans on the tube wall: pushing it along costs mu N with friction
  EXPECT_GT(first.metrics.max_push_force_n, 2.0 * other.metrics.max_push_force_n)
      << first.metrics.max_push_force_n << " vs " << other.metrics.max_push_force_n;
  EXPECT_GT(first.metrics.max_twist_torque_mnm, other.metrics.max_twist_torque_mnm);
}

// a run that dies (kill -9: no signal handler, no destructor) keeps its log up to about its
// last second, and that truncated log replays step by step
TEST(SessionCrash, AKilledRunLeavesALogThatReplays) {
  const fs::path dir = fs::temp_directory_path() / ("cathlab_session_crash_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path log_path = dir / "session.log";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // 20 s of pushing and twisting under the pedal; the parent kills it long before the end
    SessionConfig cfg = testing::tube_session(0.4);
    cfg.out_dir = dir.string();
    rig::SimRigConfig sc;
    rig::SimRig sim(sc);
    const rig::Calibration cal =
        rig::nominal_calibration(sc.device.insertion_counts_per_rev, sc.device.twist_counts_per_rev);
    sim.set_motion(std::make_shared<rig::ScriptMotion>(rig::parse_motion_script("20.0 10 20 f\n"),
                                                       cal.insertion.scale, cal.twist.scale));
    cfg.frames = static_cast<std::int64_t>(20.0 * cfg.frame_hz);
    sim.start();
    rig::LinkConfig lc;
    lc.open = rig::port_opener({sim.port_path(), rig::PortKind::kPosix});
    rig::Link link(lc);
    run_live(cfg, link, cal);
    ::_exit(0);
  }
  // wait for ~3 s of run on disk (the journal flushes about once a second), then kill it
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(15)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::error_code ec;
    const auto size = fs::file_size(log_path, ec);
    if (!ec && size > 60000) break;  // ~3 s of steps and frames
  }
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended by itself: the test did not kill it mid-run";
  const SessionLog log = read_log(log_path.string(), true);
  EXPECT_TRUE(log.truncated);
  EXPECT_GT(log.steps.size(), 100u);
  EXPECT_GE(log.frames.size(), 15u);
  SessionConfig rc = testing::tube_session(0.4);
  const SessionResult rep = run_replay(log, rc);
  EXPECT_TRUE(rep.replay_matched) << "first mismatch at step " << rep.replay_first_mismatch;
  EXPECT_EQ(rep.metrics.steps, static_cast<std::int64_t>(log.steps.size()));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cathlab::session
