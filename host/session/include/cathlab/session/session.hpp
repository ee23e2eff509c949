// session — the trainer's real-time loop without a window: the rig drives the navigation engine
// on a physics thread, the caller's thread forms fluoroscope frames from the newest result.
//
// Design note.
//  * Three threads, no waiting between them. A rig thread is the link's one consumer: it drains
//    the link into a RigTracker (absolute insertion [mm], twist [rad], pedal bits) at ~1 kHz and
//    publishes the newest RigInputs through two lock-free triple buffers (latest.hpp), one for
//    the physics thread and one for the frame loop. The physics thread takes the newest
//    insertion/twist when it is free, turns them into engine targets (inserted = initial + rig -
//    rig at the last reset, plus the keyboard's offset), calls Engine::set_target only when the
//    target moved or was not yet reached, and publishes a Snapshot (active nodes, tip, status).
//    The frame loop takes the newest snapshot and, on its own path, the newest pedal bits and the
//    link state at every tick. So a solve that runs long (16 s seen under load) only makes the
//    catheter lag: pedals, contrast, fluoroscopy time and the HUD's link status go on in real
//    time, and a slow screen only skips snapshots.
//  * Pedals come from the rig's input bits (fluoro, contrast) or-ed with the keyboard; they count
//    only while the link streams (or has just stalled): a lost link cannot report a pedal coming
//    up, so it drops the x-ray rather than holding it. C-arm, zoom, table, roadmap are frame-side;
//    catheter change and reset are requests the physics thread serves between steps.
//  * Everything that fed the engine and the image is logged (log.hpp): one record per
//    set_target call (the target it solved for), one per frame naming the step it showed and the
//    pedals, C-arm and link status it used. run_replay() feeds those records to a fresh engine
//    with no clock and no threads, so it reproduces the trajectory bit for bit (checked by hash)
//    and, with the same noise seed, the same frames.
//  * Latency rig-frame -> pixels: a snapshot carries the host arrival time of the newest rig
//    sample that went into its target; when a frame showing a moved target is finished, now -
//    arrival is one latency sample (it includes the wait for the next frame tick). Pedal
//    latency: arrival of the sample that changed the pedal bits -> the frame that used them.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cathlab/nav/model.hpp"
#include "cathlab/render/fluoroscope.hpp"
#include "cathlab/rig/calibration.hpp"
#include "cathlab/rig/link.hpp"
#include "cathlab/rig/rig_state.hpp"
#include "cathlab/session/log.hpp"
#include "cathlab/stats/percentiles.hpp"
#include "cathlab/vessel/scene.hpp"

namespace cathlab::session {

// render's defaults with an aortic flush injection: 15 mL/s (middle of the 10-20 mL/s boluses of
// Froelich et al. 1992, REFERENCES 5.2), 20 mL per press (our choice, ~1.3 s); render's default
// (7.2 mL/s, a CCA run) barely shows in a 24 mm aorta (c_mix ~ 0.05)
render::FluoroParams default_fluoro();

struct SessionConfig {
  std::string scene = "builtin:aortic_arch_I";  // file or builtin:NAME (right femoral access)
  // catheter library names or files (host/navio, data/catheters/*.json); the first is loaded
  std::vector<std::string> catheters = {"berenstein", "cobra_c2", "vertebral", "straight"};
  double catheter_length_m = 0.0;  // [m] 0: each file's length
  nav::Settings nav;
  double physics_hz = 250.0;    // at most this many engine calls per second (the solver costs about
                                // the same per call for a small increment as for 1 mm, so fewer,
                                // larger calls keep up with faster pushes)
  double frame_hz = 15.0;       // fluoroscopy pulse rate
  int width = 512, height = 512;
  render::FluoroParams fluoro = default_fluoro();
  bool simulated_rig = true;    // HUD says SIM instead of LINK
  bool always_fluoro = false;   // x-ray on without a pedal (scripts without pedal bits)
  std::int64_t frames = 0;      // stop after this many frames (0: until quit)
  bool pace_frames = true;      // frames at frame_hz on the wall clock; false: as fast as possible
  std::string out_dir;          // "" = no files; else frame_NNNNN.png, summary.json, session.log
  int png_every = 1;            // PNG of every n-th frame; 0 = none
  bool keep_every_png = false;  // live: true = the frame loop waits for a writer that is 32 files
                                // behind; false = it skips that file (counted; the session log
                                // replays it bit for bit) and keeps reading the pedals on time
  bool instructor = false;      // a second panel on the right: 3D instructor view (instructor.hpp)

  // observers and test hooks (empty in the app). before_step runs on the physics thread before
  // each engine call (a test blocks it there to stand for a long solve); after_frame on the
  // frame thread after each frame; on_rig on the rig thread after each batch of samples it
  // applied (the soak checks every host state the session used against the rig's truth).
  std::function<void(const StepRecord&)> before_step;
  std::function<void(const FrameRecord&)> after_frame;
  std::function<void(const rig::RigState&)> on_rig;
  // on the rig thread whenever the tracker's calibration problem changes (a file made on
  // another box set aside for the box's nominal scales, or used because forced; "" = none)
  std::function<void(const std::string&)> on_calibration_problem;
};
// throws std::invalid_argument naming the field
void validate(const SessionConfig& c);

// what a front end (window) asks for; headless runs have none
enum class Command {
  kQuit, kFluoroPedal, kContrast, kToggleRoadmap, kLao, kRao, kCranial, kCaudal, kZoomIn, kZoomOut,
  kTableHead, kTableFoot, kNextCatheter, kReset, kAdvance, kRetract,
};
struct UserInput {
  Command cmd;
  bool pressed = true;  // held keys report down (true) and up (false)
};

class FrontEnd {
 public:
  virtual ~FrontEnd() = default;
  virtual void show(const render::Image& img) = 0;
  virtual std::vector<UserInput> poll() = 0;  // never blocks
};

using stats::Percentiles;

struct Metrics {
  std::int64_t frames = 0, pngs = 0, steps = 0;
  std::int64_t pngs_skipped = 0;        // live frames whose file was skipped (writer behind)
  double duration_s = 0.0;              // wall clock of the frame loop
  double fluoro_time_s = 0.0;
  double contrast_used_ml = 0.0;
  double inserted_final_mm = 0.0, inserted_max_mm = 0.0;
  double max_wall_force_n = 0.0;
  double max_push_force_n = 0.0;        // largest |axial force| the hand held at the sheath
  double max_twist_torque_mnm = 0.0;    // largest |torque| about the access direction [mN m]
  double max_penetration_mm = 0.0;      // largest signed wall distance seen (<= 0: inside)
  std::int64_t steps_not_reached = 0;   // set_target calls that ended short (retried next step)
  std::string tip_vessel;               // vessel the tip ended in ("" outside all)
  std::vector<std::string> tip_vessels_visited;
  Percentiles step_ms, render_ms, latency_ms;
  Percentiles pedal_ms;                 // rig sample that changed the pedal bits -> frame using them
  std::int64_t pedal_frames_max = 0;    // most frames that began after such a sample without it
  std::int64_t rig_samples = 0;         // rig samples the rig thread applied
  std::uint32_t rig_status_seen = 0;    // every sticky device status bit any sample carried (StatusBit)
  std::string calibration_problem;      // the tracker's last calibration problem ("" = none)
  bool have_link = false;
  rig::LinkStats link;
};

struct SessionResult {
  Metrics metrics;
  SessionLog log;
  std::string summary_path, log_path;   // empty without out_dir
  bool replay_matched = true;           // replay: every step's tip and the trajectory hash equal
  std::int64_t replay_first_mismatch = -1;  // step whose tip differs first; -1 = none (or only the hash)
  Eigen::Vector3d replay_mismatch_log_tip_W{0, 0, 0};  // that step's tip as logged and as replayed [m]
  Eigen::Vector3d replay_mismatch_tip_W{0, 0, 0};
};

// the replay's verdict in words: identical, or where and how it differs from the log
std::string replay_verdict(const SessionResult& r);

// a catheter by library name or file, its length overridden if length_m > 0; throws
// std::invalid_argument naming the catheter and listing the library
nav::CatheterDef load_catheter(const std::string& spec, double length_m = 0.0);

// loads the scene named in the config (throws vessel::Error / std::runtime_error naming it)
std::shared_ptr<const vessel::Scene> load_scene(const std::string& spec);

// the live loop: `link` (started here, stopped at the end) drives the engine until `frames`
// frames were shown or the front end asked to quit. fe may be null (headless).
SessionResult run_live(const SessionConfig& cfg, rig::Link& link, const rig::Calibration& cal, FrontEnd* fe = nullptr);

// replays a log (no clock, no threads): the scene and catheters come from the log; cfg gives the
// output (out_dir, png_every) and the image parameters
SessionResult run_replay(const SessionLog& log, const SessionConfig& cfg);

// the summary as JSON text
std::string summary_json(const SessionConfig& cfg, const Metrics& m, bool replay);

// the built-in manipulation of the default demo: right femoral access up the iliac and the aorta
// into the arch and the left subclavian under fluoroscopy, with two contrast runs (lines of
// rig::parse_motion_script)
const char* demo_script();

}  // namespace cathlab::session
