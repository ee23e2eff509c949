// the frame-side keys through a front end (UserInput -> viewer): C-arm LAO and cranial, zoom and
// roadmap. The C-arm state in the frame log must move exactly as the key rates say, and the
// picture the front end is shown must be the one the fluoroscope forms for that C-arm (noise,
// filter and HUD off, so a picture depends on the C-arm, the catheter and the contrast only).
#include <algorithm>
#include <cstdlib>
#include <memory>

#include <gtest/gtest.h>

#include "cathlab/nav/engine.hpp"
#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/session/adapt.hpp"
#include "cathlab/session/session.hpp"
#include "tube_session.hpp"

namespace cathlab::session {
namespace {

// the key plan, in frames after the first frame that shows the catheter
struct Plan {
  static constexpr int kLaoDown = 2, kLaoUp = 8;        // 6 frames of LAO at 0.5 rad/s
  static constexpr int kCraDown = 10, kCraUp = 13;      // 3 frames of cranial at 0.3 rad/s
  static constexpr int kZoom = 15;                      // one zoom-in step (-0.04 m of field)
  static constexpr int kInjectDown = 18, kInjectUp = 24;
};

int max_diff(const render::Image& a, const render::Image& b) {
  int m = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
  return m;
}

class KeyPlayer final : public FrontEnd {
 public:
  // the frames so far (the session's after_frame hook fills them)
  std::vector<FrameRecord> frames;
  std::vector<render::Image> shown;
  int start = -1;               // first frame with the catheter
  int washed = -1;              // first frame after the bolus identical to the one before
  int roadmap_on = -1, roadmap_off = -1;

  void show(const render::Image& img) override { shown.push_back(img); }
  std::vector<UserInput> poll() override {
    const int k = static_cast<int>(frames.size());  // the frame about to be formed
    if (start < 0) {
      if (!frames.empty() && frames.back().step >= 0) start = k;
      else return {};
    }
    const int rel = k - start;
    std::vector<UserInput> out;
    if (rel == Plan::kLaoDown) out.push_back({Command::kLao, true});
    if (rel == Plan::kLaoUp) out.push_back({Command::kLao, false});
    if (rel == Plan::kCraDown) out.push_back({Command::kCranial, true});
    if (rel == Plan::kCraUp) out.push_back({Command::kCranial, false});
    if (rel == Plan::kZoom) out.push_back({Command::kZoomIn, true});
    if (rel == Plan::kInjectDown) out.push_back({Command::kContrast, true});
    if (rel == Plan::kInjectUp) out.push_back({Command::kContrast, false});
    // washed out: the last picture is back to the one before the bolus (same C-arm) to within
    // one grey level (the wash-out is exponential; its tail lingers below a display level)
    if (rel > Plan::kInjectUp && washed < 0 && max_diff(shown.back(), shown[start + Plan::kInjectDown - 1]) <= 1)
      washed = k - 1;
    if (washed >= 0 && roadmap_on < 0) {
      roadmap_on = k;
      out.push_back({Command::kToggleRoadmap, true});
    } else if (roadmap_on >= 0 && roadmap_off < 0 && k == roadmap_on + 2) {
      roadmap_off = k;
      out.push_back({Command::kToggleRoadmap, true});
    } else if (roadmap_off >= 0 && k == roadmap_off + 2) {
      out.push_back({Command::kQuit, true});
    }
    return out;
  }
};

TEST(SessionFrontEnd, CArmZoomAndRoadmapKeysChangeTheStateAndThePicture) {
  SessionConfig cfg = testing::tube_session(0.3);
  cfg.always_fluoro = true;
  cfg.fluoro.noise = false;
  cfg.fluoro.filter_weight = 1.0;
  cfg.fluoro.hud = false;
  cfg.fluoro.coarse_background_while_moving = false;
  cfg.frames = 600;  // 40 s: a bound only (washout ends it much sooner)
  KeyPlayer keys;
  cfg.after_frame = [&](const FrameRecord& f) { keys.frames.push_back(f); };
  rig::SimRigConfig sc;
  rig::SimRig sim(sc);
  const auto cal = rig::nominal_calibration(sc.device.insertion_counts_per_rev, sc.device.twist_counts_per_rev);
  sim.set_motion(std::make_shared<rig::ScriptMotion>(rig::parse_motion_script("60 0 0 -\n"), cal.insertion.scale,
                                                     cal.twist.scale));
  sim.start();
  rig::LinkConfig lc;
  lc.open = rig::port_opener({sim.port_path(), rig::PortKind::kPosix});
  rig::Link link(lc);
  const SessionResult res = run_live(cfg, link, cal, &keys);
  sim.stop();
  ASSERT_GE(keys.start, 0);
  ASSERT_GE(keys.roadmap_off, 0) << "the bolus never washed out";
  ASSERT_EQ(keys.shown.size(), res.log.frames.size());
  const auto& fr = res.log.frames;
  const int s = keys.start;

  // the state: LAO for 6 frame periods at 0.5 rad/s, cranial for 3 at 0.3 rad/s, one zoom step
  auto scene = load_scene(cfg.scene);
  const render::CArmPose home = carm_from_scene(*scene);
  const double dt = 1.0 / cfg.frame_hz;
  EXPECT_EQ(fr[s + Plan::kLaoDown - 1].carm.lao_rad, home.lao_rad);
  EXPECT_NEAR(fr[s + Plan::kLaoUp].carm.lao_rad - home.lao_rad, 6 * 0.5 * dt, 1e-12);
  EXPECT_NEAR(fr.back().carm.lao_rad - home.lao_rad, 6 * 0.5 * dt, 1e-12);
  EXPECT_EQ(fr[s + Plan::kCraDown - 1].carm.cranial_rad, home.cranial_rad);
  EXPECT_NEAR(fr.back().carm.cranial_rad - home.cranial_rad, 3 * 0.3 * dt, 1e-12);
  EXPECT_EQ(fr[s + Plan::kZoom - 1].carm.field_m, home.field_m);
  EXPECT_NEAR(fr[s + Plan::kZoom].carm.field_m, home.field_m - 0.04, 1e-12);
  for (int k = 0; k < static_cast<int>(fr.size()); ++k)
    EXPECT_EQ(fr[k].roadmap, k >= keys.roadmap_on && k < keys.roadmap_off) << "frame " << k;

  // the pictures: each still C-arm's frame is what a fresh fluoroscope forms for that pose, and
  // not what it forms for the pose before the key
  nav::Engine eng(scene, load_catheter("straight", cfg.catheter_length_m), cfg.nav);
  eng.reset();
  for (const auto& st : res.log.steps) {
    if (st.step > fr[s + Plan::kInjectDown - 1].step) break;
    eng.set_target(st.target_inserted_m, st.target_twist_rad);
  }
  // the catheter does not move (the rig is still): every step's tip is the first one's
  for (const auto& st : res.log.steps) ASSERT_EQ(st.tip_W, res.log.steps.front().tip_W);
  render::CatheterPose pose;
  to_pose(eng, pose);
  const render::Anatomy anatomy = to_anatomy(*scene);
  auto form = [&](const render::CArmPose& c) {
    render::Fluoroscope f(anatomy, cfg.width, cfg.height, cfg.fluoro);
    render::FrameInput in;
    in.catheter = &pose;
    in.carm = c;
    in.fluoro_pedal = true;
    in.inserted_length_m = eng.inserted_m();
    return f.render(in);
  };
  const render::Image before = form(home);
  EXPECT_TRUE(keys.shown[s + Plan::kLaoDown - 1].rgba == before.rgba);
  const int after_lao = s + Plan::kCraDown - 1, after_cra = s + Plan::kZoom - 1, after_zoom = s + Plan::kInjectDown - 1;
  EXPECT_TRUE(keys.shown[after_lao].rgba == form(fr[after_lao].carm).rgba);
  EXPECT_FALSE(keys.shown[after_lao].rgba == before.rgba);
  EXPECT_TRUE(keys.shown[after_cra].rgba == form(fr[after_cra].carm).rgba);
  EXPECT_FALSE(keys.shown[after_cra].rgba == keys.shown[after_lao].rgba);
  EXPECT_TRUE(keys.shown[after_zoom].rgba == form(fr[after_zoom].carm).rgba);
  EXPECT_FALSE(keys.shown[after_zoom].rgba == keys.shown[after_cra].rgba);

  // contrast went in, washed out (the live picture is the plain one again), and the roadmap
  // shows the opacified lumen over it until toggled off
  EXPECT_GT(res.metrics.contrast_used_ml, 0.0);
  // the bolus showed (tens of grey levels), then washed out to the plain picture of this C-arm
  int peak = 0;
  for (int k = s + Plan::kInjectDown; k < keys.washed; ++k) peak = std::max(peak, max_diff(keys.shown[k], keys.shown[keys.washed]));
  EXPECT_GT(peak, 20);
  EXPECT_LE(max_diff(keys.shown[keys.washed], form(fr[keys.washed].carm)), 1);
  // the roadmap: the subtracted lumen, far above that (tens of grey levels)
  EXPECT_GT(max_diff(keys.shown[keys.roadmap_on], keys.shown[keys.washed]), 50);
  EXPECT_LE(max_diff(keys.shown[keys.roadmap_off], keys.shown[keys.washed]), 1);
}

}  // namespace
}  // namespace cathlab::session
