// session — the live loop, the replay and the summary (design note in the header).
#include "cathlab/session/session.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "cathlab/nav/engine.hpp"
#include "cathlab/render_io/png.hpp"
#include "cathlab/rig/status_text.hpp"
#include "cathlab/rig/rig_state.hpp"
#include "cathlab/session/adapt.hpp"
#include "cathlab/session/instructor.hpp"
#include "cathlab/navio/catheter_json.hpp"
#include "cathlab/session/latest.hpp"
#include "cathlab/vesselio/scene_json.hpp"

namespace cathlab::session {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// what the physics thread hands to the frame loop
struct Snapshot {
  std::int64_t step = -1;            // -1: nothing yet
  render::CatheterPose pose;         // active nodes in render's frame
  double inserted_m = 0.0;
  double max_wall_force_n = 0.0;
  int tip_vessel = -1;
  std::int64_t rig_arrival_ns = 0;   // newest rig sample in this step's target
  bool moved = false;                // this step's target differed from the previous one
};

// what the rig thread hands to the physics thread and to the frame loop
struct RigInputs {
  double insertion_m = 0.0, twist_rad = 0.0;  // tracker state (held while the link is down)
  std::uint32_t inputs = 0;          // pedal levels as they count (0 unless the link streams)
  std::uint32_t status = 0;          // the device's sticky status bits of the newest sample
  std::uint32_t seq = 0;
  std::int64_t arrival_ns = 0;       // newest sample applied
  std::int64_t edge_arrival_ns = 0;  // the sample (or link change) at which `inputs` last changed
  std::int64_t samples = 0;
};

// pedals count while samples come (or have only just stopped coming)
bool pedals_live(rig::LinkState s) { return s == rig::LinkState::kStreaming || s == rig::LinkState::kStalled; }

// the engine plus the catheter list: applies step records (live and replay alike)
class Sim {
 public:
  Sim(std::shared_ptr<const vessel::Scene> scene, const std::vector<std::string>& catheters, double length_m,
      const nav::Settings& settings)
      : scene_(std::move(scene)), settings_(settings) {
    for (const auto& spec : catheters) defs_.push_back(load_catheter(spec, length_m));
    build(0);
  }

  // one record: rebuild/reset if asked, then set_target; fills the record's tip
  const nav::StepReport& apply(StepRecord& r) {
    if (r.catheter != current_) build(r.catheter);
    else if (r.reset) engine_->reset();
    const nav::StepReport& rep = engine_->set_target(r.target_inserted_m, r.target_twist_rad);
    r.tip_W = rep.tip_W;
    const auto pos = engine_->positions();
    for (int i = engine_->first_node(); i < static_cast<int>(pos.size()); ++i) hash_ = fnv1a(hash_, pos[i].data(), 3);
    return rep;
  }

  nav::Engine& engine() { return *engine_; }
  std::uint64_t hash() const { return hash_; }
  int current() const { return current_; }
  int count() const { return static_cast<int>(defs_.size()); }
  double initial_inserted_m() const { return settings_.initial_inserted_m; }

 private:
  void build(int k) {
    engine_.reset();
    engine_ = std::make_unique<nav::Engine>(scene_, defs_.at(k), settings_);
    engine_->reset();
    current_ = k;
  }
  std::shared_ptr<const vessel::Scene> scene_;
  nav::Settings settings_;
  std::vector<nav::CatheterDef> defs_;
  std::unique_ptr<nav::Engine> engine_;
  int current_ = -1;
  std::uint64_t hash_ = kFnvOffset;
};

// PNG files written on their own thread, so disk and compression never hold up the frame loop.
// At most kDepth frames wait; beyond that try_push() refuses (the live loop skips that file and
// counts it: a frame held for the disk would read the pedals late, and under load the writer,
// at nice +10, fell to ~4 frames/s and took the demo's second contrast run with it) or push()
// waits (runs that must have every file: replay, tests).
class PngWriter {
 public:
  PngWriter() : thread_([this] { run(); }) {}
  ~PngWriter() {
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void push(std::string path, const render::Image& img) {
    std::unique_lock<std::mutex> lk(m_);
    cv_.wait(lk, [&] { return q_.size() < kDepth; });
    q_.push_back({std::move(path), img});
    cv_.notify_all();
  }
  bool try_push(std::string path, const render::Image& img) {
    std::unique_lock<std::mutex> lk(m_);
    if (q_.size() >= kDepth) return false;
    q_.push_back({std::move(path), img});
    cv_.notify_all();
    return true;
  }
  std::string error() {
    std::lock_guard<std::mutex> lk(m_);
    return error_;
  }

 private:
  static constexpr std::size_t kDepth = 32;
  void run() {
    // below the link reader and the solver: PNG compression is the heaviest work in a headless
    // run and must not starve the rig's reader (the device drops frames when nobody reads)
    setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), 10);
    for (;;) {
      std::pair<std::string, render::Image> job;
      {
        std::unique_lock<std::mutex> lk(m_);
        cv_.wait(lk, [&] { return stop_ || !q_.empty(); });
        if (q_.empty()) return;
        job = std::move(q_.front());
        q_.pop_front();
      }
      cv_.notify_all();
      try {
        render_io::write_png(job.first, job.second);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lk(m_);
        if (error_.empty()) error_ = e.what();
      }
    }
  }
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::pair<std::string, render::Image>> q_;
  bool stop_ = false;
  std::string error_;
  std::thread thread_;
};

// the frame side: C-arm, pedals, roadmap, the fluoroscope, PNG output and the frame log
class Viewer {
 public:
  Viewer(const SessionConfig& cfg, const vessel::Scene& scene, bool may_skip_png)
      : may_skip_png_(may_skip_png), cfg_(cfg), anatomy_(to_anatomy(scene)), fluoro_(anatomy_, cfg.width, cfg.height, cfg.fluoro),
        home_(carm_from_scene(scene)), carm_(home_) {
    if (!cfg.out_dir.empty()) std::filesystem::create_directories(cfg.out_dir);
  }

  // keyboard: frame-side commands here; physics-side ones returned for the caller
  void handle(const UserInput& in, double dt_s) {
    (void)dt_s;
    switch (in.cmd) {
      case Command::kFluoroPedal: key_fluoro_ = in.pressed; break;
      case Command::kContrast: key_inject_ = in.pressed; break;
      case Command::kToggleRoadmap: if (in.pressed) roadmap_ = !roadmap_; break;
      case Command::kLao: lao_rate_ = in.pressed ? 0.5 : 0.0; break;
      case Command::kRao: lao_rate_ = in.pressed ? -0.5 : 0.0; break;
      case Command::kCranial: cra_rate_ = in.pressed ? 0.3 : 0.0; break;
      case Command::kCaudal: cra_rate_ = in.pressed ? -0.3 : 0.0; break;
      case Command::kZoomIn: if (in.pressed) carm_.field_m = std::max(0.12, carm_.field_m - 0.04); break;
      case Command::kZoomOut: if (in.pressed) carm_.field_m = std::min(0.40, carm_.field_m + 0.04); break;
      case Command::kTableHead: if (in.pressed) carm_.isocentre_m.z() += 0.03; break;
      case Command::kTableFoot: if (in.pressed) carm_.isocentre_m.z() -= 0.03; break;
      case Command::kReset: if (in.pressed) { carm_ = home_; roadmap_ = false; } break;
      default: break;
    }
  }
  void advance_arm(double dt_s) {
    carm_.lao_rad = std::clamp(carm_.lao_rad + lao_rate_ * dt_s, -1.6, 1.6);
    carm_.cranial_rad = std::clamp(carm_.cranial_rad + cra_rate_ * dt_s, -0.7, 0.7);
  }

  // the frame record for this tick from the snapshot
  // the frame record for this tick: the snapshot's step, the rig's pedal bits and link status
  FrameRecord record(std::int64_t k, double t_s, std::int64_t step, std::uint32_t rig_inputs,
                     render::LinkStatus link) const {
    FrameRecord r;
    r.frame = k;
    r.t_s = t_s;
    r.step = step;
    r.fluoro = cfg_.always_fluoro || key_fluoro_ || (rig_inputs & cathlab_rig_InputBit_INPUT_PEDAL_FLUORO);
    r.inject = key_inject_ || (rig_inputs & cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);
    r.roadmap = roadmap_;
    r.carm = carm_;
    r.link = link;
    return r;
  }

  // forms (and writes) one frame; returns the image formation time [ms]
  double frame(const FrameRecord& r, const render::CatheterPose* pose, double inserted_m, double force_n) {
    render::FrameInput in;
    in.t_s = r.t_s;
    in.catheter = pose;
    in.carm = r.carm;
    in.fluoro_pedal = r.fluoro;
    in.inject = r.inject;
    in.roadmap = r.roadmap;
    in.inserted_length_m = inserted_m;
    in.tip_wall_force_n = force_n;
    in.link = r.link;
    in.rig_fault = rig::status_hud_text(r.rig_status);
    const auto t0 = Clock::now();
    fluoro_.render(in);
    const double ms = ms_since(t0);
    if (cfg_.instructor) compose(r, pose);
    if (!cfg_.out_dir.empty() && cfg_.png_every > 0 && r.frame % cfg_.png_every == 0) {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05lld.png", static_cast<long long>(r.frame));
      if (!writer_) writer_ = std::make_unique<PngWriter>();
      const std::string path = (std::filesystem::path(cfg_.out_dir) / name).string();
      if (may_skip_png_) {
        if (writer_->try_push(path, image())) {
          ++pngs_;
        } else {
          ++pngs_skipped_;
          std::error_code ec;  // no stale file of an earlier run under this frame's name
          std::filesystem::remove(path, ec);
        }
      } else {
        writer_->push(path, image());
        ++pngs_;
      }
    }
    return ms;
  }

  const render::Image& image() const { return cfg_.instructor ? both_ : fluoro_.image(); }
  const render::Fluoroscope& fluoroscope() const { return fluoro_; }
  const render::Anatomy& anatomy() const { return anatomy_; }
  std::int64_t pngs() const { return pngs_; }
  std::int64_t pngs_skipped() const { return pngs_skipped_; }
  // waits for the PNG files; throws if one could not be written
  void flush() {
    if (!writer_) return;
    const std::string err = writer_->error();
    writer_.reset();
    if (!err.empty()) throw std::runtime_error(err);
  }

 private:
  // fluoroscope | instructor view, side by side; the instructor looks from 45 degrees further
  // round than the C-arm so the two views together give the depth, over the whole femoral route
  void compose(const FrameRecord& r, const render::CatheterPose* pose) {
    InstructorView v;
    v.azimuth_rad = r.carm.lao_rad + 0.785;
    v.centre_m = r.carm.isocentre_m - Eigen::Vector3d(0.0, 0.0, 0.15);  // down to show the iliacs
    v.field_m = 0.7;
    draw_instructor(instr_, cfg_.width, cfg_.height, anatomy_, pose, v);
    const render::Image& f = fluoro_.image();
    both_.resize(2 * cfg_.width, cfg_.height);
    const std::size_t row = static_cast<std::size_t>(cfg_.width) * 4;
    for (int y = 0; y < cfg_.height; ++y) {
      std::copy_n(f.rgba.data() + y * row, row, both_.rgba.data() + 2 * y * row);
      std::copy_n(instr_.rgba.data() + y * row, row, both_.rgba.data() + 2 * y * row + row);
    }
  }
  render::Image instr_, both_;
  bool may_skip_png_;
  std::int64_t pngs_skipped_ = 0;
  std::unique_ptr<PngWriter> writer_;
  const SessionConfig& cfg_;
  render::Anatomy anatomy_;
  render::Fluoroscope fluoro_;
  render::CArmPose home_, carm_;
  bool key_fluoro_ = false, key_inject_ = false, roadmap_ = false;
  double lao_rate_ = 0.0, cra_rate_ = 0.0;
  std::int64_t pngs_ = 0;
};

render::LinkStatus hud_link(rig::LinkState s, bool simulated) {
  switch (s) {
    case rig::LinkState::kStreaming: return simulated ? render::LinkStatus::kSimulated : render::LinkStatus::kConnected;
    case rig::LinkState::kStalled: return render::LinkStatus::kStale;
    case rig::LinkState::kStopped: return render::LinkStatus::kNone;
    default: return render::LinkStatus::kLost;
  }
}

void fill_snapshot(Snapshot& s, nav::Engine& e, std::int64_t step) {
  s.step = step;
  to_pose(e, s.pose);
  s.inserted_m = e.inserted_m();
  s.max_wall_force_n = e.report().max_wall_force_n;
  s.tip_vessel = e.tip_vessel();
}

// the running figures both loops keep
struct Tally {
  std::vector<double> step_ms, render_ms, latency_ms, pedal_ms;
  std::int64_t pedal_frames_max = 0, rig_samples = 0;
  double inserted_max_m = 0.0, max_force_n = 0.0, max_pen_m = -std::numeric_limits<double>::infinity();
  double max_push_n = 0.0, max_torque_nm = 0.0;
  std::int64_t not_reached = 0;
  std::vector<int> visited;
  void step(const nav::StepReport& r) {
    step_ms.push_back(r.solve_time_s * 1e3);
    inserted_max_m = std::max(inserted_max_m, r.inserted_m);
    max_force_n = std::max(max_force_n, r.max_wall_force_n);
    max_push_n = std::max(max_push_n, std::abs(r.insertion_force_n));
    max_torque_nm = std::max(max_torque_nm, std::abs(r.insertion_torque_nm));
    max_pen_m = std::max(max_pen_m, r.max_penetration_m);
    if (!r.reached) ++not_reached;
    if (r.tip_vessel >= 0 && std::find(visited.begin(), visited.end(), r.tip_vessel) == visited.end())
      visited.push_back(r.tip_vessel);
  }
};

// journal: the live run's streamed log (closed here with the trajectory line); without one
// (a replay writes no log) nothing is written
void finish(SessionResult& res, const SessionConfig& cfg, const Tally& t, Sim& sim, const Viewer& v,
            double duration_s, bool replay, LogJournal* journal = nullptr) {
  Metrics& m = res.metrics;
  m.frames = static_cast<std::int64_t>(res.log.frames.size());
  m.steps = static_cast<std::int64_t>(res.log.steps.size());
  m.pngs = v.pngs();
  m.pngs_skipped = v.pngs_skipped();
  m.duration_s = duration_s;
  m.fluoro_time_s = v.fluoroscope().stats().fluoro_time_s;
  m.contrast_used_ml = v.fluoroscope().stats().contrast_used_m3 * 1e6;
  m.inserted_final_mm = sim.engine().inserted_m() * 1e3;
  m.inserted_max_mm = t.inserted_max_m * 1e3;
  m.max_wall_force_n = t.max_force_n;
  m.max_push_force_n = t.max_push_n;
  m.max_twist_torque_mnm = t.max_torque_nm * 1e3;
  m.max_penetration_mm = std::isfinite(t.max_pen_m) ? t.max_pen_m * 1e3 : 0.0;
  m.steps_not_reached = t.not_reached;
  const auto& tree = sim.engine().model().scene->tree;
  const int tv = sim.engine().tip_vessel();
  m.tip_vessel = tv >= 0 ? tree.vessel(tv).name : "";
  for (int i : t.visited) m.tip_vessels_visited.push_back(tree.vessel(i).name);
  m.step_ms = stats::percentiles(t.step_ms);
  m.render_ms = stats::percentiles(t.render_ms);
  m.latency_ms = stats::percentiles(t.latency_ms);
  m.pedal_ms = stats::percentiles(t.pedal_ms);
  m.pedal_frames_max = t.pedal_frames_max;
  m.rig_samples = t.rig_samples;
  res.log.trajectory_hash = sim.hash();
  if (!cfg.out_dir.empty()) {
    const std::filesystem::path dir(cfg.out_dir);
    res.summary_path = (dir / "summary.json").string();
    std::ofstream(res.summary_path) << summary_json(cfg, m, replay) << "\n";
    if (!replay && journal != nullptr && journal->is_open()) {
      res.log_path = (dir / "session.log").string();
      journal->finish(res.log.trajectory_hash);
    }
  }
}

}  // namespace

render::FluoroParams default_fluoro() {
  render::FluoroParams p;
  p.contrast.injection_rate_m3_s = 15e-6;
  p.contrast.bolus_volume_m3 = 20e-6;
  return p;
}

nav::CatheterDef load_catheter(const std::string& spec, double length_m) {
  nav::CatheterDef def;
  try {
    def = navio::load_catheter(spec);
  } catch (const std::exception& e) {
    std::string known;
    for (const auto& n : navio::catheter_names()) known += " " + n;
    throw std::invalid_argument(std::string("catheter '") + spec + "': " + e.what() + " (library:" + known + ")");
  }
  if (length_m > 0.0) def.length_m = length_m;
  const std::string err = nav::validate_catheter(def);
  if (!err.empty()) throw std::invalid_argument("catheter '" + spec + "': " + err);
  return def;
}

void validate(const SessionConfig& c) {
  if (c.catheters.empty()) throw std::invalid_argument("catheters: at least one catheter");
  for (const auto& n : c.catheters) load_catheter(n, c.catheter_length_m);  // throws naming the unknown one
  if (!(c.catheter_length_m == 0.0 || (c.catheter_length_m > 0.05 && c.catheter_length_m < 3.0)))
    throw std::invalid_argument("catheter_length_m: 0 (the file's) or in (0.05, 3) m");
  if (!(c.physics_hz > 0 && c.physics_hz <= 100000)) throw std::invalid_argument("physics_hz: must be in (0, 1e5]");
  if (!(c.frame_hz > 0 && c.frame_hz <= 240)) throw std::invalid_argument("frame_hz: must be in (0, 240]");
  if (c.width < 16 || c.height < 16 || c.width > 4096 || c.height > 4096) throw std::invalid_argument("width/height: 16..4096 px");
  if (c.frames < 0) throw std::invalid_argument("frames: must be >= 0");
  if (c.png_every < 0) throw std::invalid_argument("png_every: must be >= 0");
  const std::string s = nav::validate_settings(c.nav);
  if (!s.empty()) throw std::invalid_argument("nav: " + s);
  render::validate(c.fluoro);
}

std::shared_ptr<const vessel::Scene> load_scene(const std::string& spec) {
  return std::make_shared<const vessel::Scene>(vessel::build_scene(vesselio::load_scene(spec)));
}

SessionResult run_live(const SessionConfig& cfg, rig::Link& link, const rig::Calibration& cal, FrontEnd* fe) {
  validate(cfg);
  rig::validate(cal);
  auto scene = load_scene(cfg.scene);
  Sim sim(scene, cfg.catheters, cfg.catheter_length_m, cfg.nav);
  Viewer viewer(cfg, *scene, !cfg.keep_every_png);
  SessionResult res;
  res.log.scene = cfg.scene;
  res.log.catheters = cfg.catheters;
  res.log.width = cfg.width;
  res.log.height = cfg.height;
  res.log.frame_hz = cfg.frame_hz;
  res.log.wall_friction = cfg.nav.wall_friction;
  // the log is streamed as the run goes (a run that dies keeps all but its last second):
  // the physics thread hands its step records over, the frame loop writes them and its frames
  LogJournal journal;
  if (!cfg.out_dir.empty()) journal.open((std::filesystem::path(cfg.out_dir) / "session.log").string(), res.log);
  std::mutex journal_mutex;
  std::vector<StepRecord> journal_pending, journal_batch;
  auto journal_steps = [&] {
    {
      std::lock_guard<std::mutex> lk(journal_mutex);
      journal_batch.swap(journal_pending);
    }
    for (const StepRecord& s : journal_batch) journal.step(s);
    journal_batch.clear();
  };
  const std::int64_t flush_every = std::max<std::int64_t>(1, std::llround(cfg.frame_hz));

  // snapshot slots sized once: the pose never has more nodes than the rod
  Latest<Snapshot> latest;
  for (int i = 0; i < 3; ++i) latest.slot(i).pose.nodes_m.reserve(static_cast<std::size_t>(sim.engine().node_count()) + 1);
  // the rig's newest inputs, one buffer per reader (a triple buffer has one reader)
  Latest<RigInputs> rig_to_physics, rig_to_frames;

  // requests from the frame loop to the physics thread
  std::mutex req_mutex;
  int req_next_catheter = 0, req_reset = 0;
  double req_push_rate_m_s = 0.0;
  std::atomic<bool> running{true}, rig_running{true};
  Tally tally;  // physics-owned until the join
  std::int64_t rig_samples = 0;  // rig-thread-owned until the join
  std::uint32_t rig_status_seen = 0;
  std::string calibration_problem;  // rig-thread-owned until the join

  // the rig thread: the link's one consumer. Draining is cheap, so it never lags the link by
  // more than its 1 ms nap, whatever the solver does.
  std::thread rig_reader([&] {
    rig::RigTracker tracker(cal);
    rig::RigSample s;
    RigInputs in;
    rig::LinkState last_state = rig::LinkState::kStopped;
    while (rig_running.load(std::memory_order_acquire)) {
      int n = 0;
      while (link.pop(s)) {
        tracker.apply(s);
        rig_status_seen |= s.status;
        if (tracker.problem() != calibration_problem) {
          calibration_problem = tracker.problem();
          if (cfg.on_calibration_problem) cfg.on_calibration_problem(calibration_problem);
        }
        in.arrival_ns = s.arrival_ns;
        in.seq = s.seq;
        ++n;
      }
      const rig::LinkState st = link.state();
      if (n > 0 || st != last_state) {
        const rig::RigState& rs = tracker.state();
        const std::uint32_t bits = pedals_live(st) ? rs.inputs : 0u;
        if (bits != in.inputs) in.edge_arrival_ns = n > 0 ? in.arrival_ns : rig::Link::now_ns();
        in.inputs = bits;
        in.status = rs.status;
        in.insertion_m = rs.insertion.value * 1e-3;
        in.twist_rad = rs.twist.value;
        in.samples += n;
        rig_to_physics.back() = in;
        rig_to_physics.publish();
        rig_to_frames.back() = in;
        rig_to_frames.publish();
        last_state = st;
        if (n > 0 && cfg.on_rig) cfg.on_rig(rs);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    rig_samples = in.samples;
  });

  std::thread physics([&] {
    double ref_ins_m = 0.0, ref_tw_rad = 0.0, kb_offset_m = 0.0;
    double last_ins = std::numeric_limits<double>::quiet_NaN(), last_tw = last_ins;
    bool reached = true, pending_reset = false;
    int catheter = 0;
    const auto period = std::chrono::duration<double>(1.0 / cfg.physics_hz);
    auto last_t = Clock::now();
    while (running.load(std::memory_order_acquire)) {
      const auto t_start = Clock::now();
      rig_to_physics.take();  // the newest rig state; samples in between are not needed (absolute)
      const RigInputs& ri = rig_to_physics.front();
      double push_rate = 0.0;
      {
        std::lock_guard<std::mutex> lk(req_mutex);
        push_rate = req_push_rate_m_s;
        if (req_next_catheter > 0) {
          catheter = (catheter + req_next_catheter) % sim.count();
          req_next_catheter = 0;
          pending_reset = true;
        }
        if (req_reset > 0) {
          req_reset = 0;
          pending_reset = true;
        }
      }
      const double dt = std::chrono::duration<double>(t_start - last_t).count();
      last_t = t_start;
      kb_offset_m += push_rate * std::min(dt, 0.05);
      if (pending_reset) {
        // the catheter goes back to the sheath; the rig's present position becomes its zero
        ref_ins_m = ri.insertion_m;
        ref_tw_rad = ri.twist_rad;
        kb_offset_m = 0.0;
      }
      StepRecord r;
      r.step = static_cast<std::int64_t>(res.log.steps.size());
      r.catheter = catheter;
      r.reset = pending_reset;
      r.target_inserted_m = sim.initial_inserted_m() + (ri.insertion_m - ref_ins_m) + kb_offset_m;
      r.target_twist_rad = ri.twist_rad - ref_tw_rad;
      r.inputs = ri.inputs;
      r.rig_seq = ri.seq;
      const bool moved = r.target_inserted_m != last_ins || r.target_twist_rad != last_tw;
      const bool first = res.log.steps.empty();
      if (moved || !reached || pending_reset || first) {
        if (cfg.before_step) cfg.before_step(r);
        const nav::StepReport& rep = sim.apply(r);
        reached = rep.reached;
        tally.step(rep);
        res.log.steps.push_back(r);
        if (journal.is_open()) {
          std::lock_guard<std::mutex> lk(journal_mutex);
          journal_pending.push_back(r);
        }
        last_ins = r.target_inserted_m;
        last_tw = r.target_twist_rad;
        pending_reset = false;
        Snapshot& out = latest.back();
        fill_snapshot(out, sim.engine(), r.step);
        out.rig_arrival_ns = ri.arrival_ns;
        out.moved = moved;
        latest.publish();
      }
      std::this_thread::sleep_until(t_start + period);
    }
  });

  link.start();
  const auto t0 = Clock::now();
  std::int64_t last_arrival = 0, last_edge = 0;
  std::deque<std::int64_t> frame_starts_ns;  // when recent frames took the rig's inputs
  Snapshot empty;
  // frames on the wall clock: the next tick after the last frame; a late frame is not caught up
  // by a burst (a monitor shows the newest picture, it does not queue old ones)
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg.frame_hz));
  auto tick = t0;
  for (std::int64_t k = 0; cfg.frames == 0 || k < cfg.frames; ++k) {
    double t_s = static_cast<double>(k) / cfg.frame_hz;
    if (cfg.pace_frames) {
      std::this_thread::sleep_until(tick);
      const auto now = Clock::now();
      tick = std::max(tick + period, now);
      t_s = std::max(k > 0 ? res.log.frames.back().t_s : 0.0, std::chrono::duration<double>(now - t0).count());
    }
    bool quit = false;
    if (fe) {
      for (const UserInput& in : fe->poll()) {
        if (in.cmd == Command::kQuit) quit = true;
        viewer.handle(in, 1.0 / cfg.frame_hz);
        std::lock_guard<std::mutex> lk(req_mutex);
        if (in.cmd == Command::kNextCatheter && in.pressed) ++req_next_catheter;
        if (in.cmd == Command::kReset && in.pressed) ++req_reset;
        if (in.cmd == Command::kAdvance) req_push_rate_m_s = in.pressed ? 0.03 : 0.0;
        if (in.cmd == Command::kRetract) req_push_rate_m_s = in.pressed ? -0.03 : 0.0;
      }
    }
    if (quit) break;
    viewer.advance_arm(1.0 / cfg.frame_hz);
    latest.take();
    const Snapshot& snap = latest.front().step >= 0 ? latest.front() : empty;
    // the rig's pedals and the link status on their own path: never older than the rig thread's nap
    rig_to_frames.take();
    const RigInputs& ri = rig_to_frames.front();
    const std::int64_t read_ns = rig::Link::now_ns();
    const rig::LinkState ls = link.state();
    const std::uint32_t bits = pedals_live(ls) ? ri.inputs : 0u;
    FrameRecord fr = viewer.record(k, t_s, snap.step, bits, hud_link(ls, cfg.simulated_rig));
    fr.rig_status = pedals_live(ls) ? ri.status : 0u;
    if (ri.edge_arrival_ns > last_edge) {
      // a pedal change: how long since its sample, and how many frames began after it without it
      tally.pedal_ms.push_back(static_cast<double>(read_ns - ri.edge_arrival_ns) * 1e-6);
      const auto late = std::count_if(frame_starts_ns.begin(), frame_starts_ns.end(),
                                      [&](std::int64_t t) { return t > ri.edge_arrival_ns; });
      tally.pedal_frames_max = std::max<std::int64_t>(tally.pedal_frames_max, late);
      last_edge = ri.edge_arrival_ns;
    }
    frame_starts_ns.push_back(read_ns);
    if (frame_starts_ns.size() > 256) frame_starts_ns.pop_front();
    tally.render_ms.push_back(
        viewer.frame(fr, snap.step >= 0 ? &snap.pose : nullptr, snap.inserted_m, snap.max_wall_force_n));
    if (fe) fe->show(viewer.image());
    if (snap.moved && snap.rig_arrival_ns > last_arrival) {
      tally.latency_ms.push_back(static_cast<double>(rig::Link::now_ns() - snap.rig_arrival_ns) * 1e-6);
      last_arrival = snap.rig_arrival_ns;
    }
    res.log.frames.push_back(fr);
    if (journal.is_open()) {
      journal_steps();  // every step up to the one this frame showed is handed over by now
      journal.frame(fr);
      if ((k + 1) % flush_every == 0) journal.flush();
    }
    if (cfg.after_frame) cfg.after_frame(fr);
  }
  const double duration_s = ms_since(t0) * 1e-3;
  running.store(false, std::memory_order_release);
  physics.join();
  rig_running.store(false, std::memory_order_release);
  rig_reader.join();
  link.stop();
  viewer.flush();
  tally.rig_samples = rig_samples;
  res.metrics.rig_status_seen = rig_status_seen;
  res.metrics.calibration_problem = calibration_problem;
  res.metrics.have_link = true;
  res.metrics.link = link.stats();
  if (journal.is_open()) journal_steps();  // the steps after the last frame
  finish(res, cfg, tally, sim, viewer, duration_s, false, &journal);
  return res;
}

SessionResult run_replay(const SessionLog& log, const SessionConfig& cfg_in) {
  SessionConfig cfg = cfg_in;
  cfg.scene = log.scene;
  cfg.catheters = log.catheters;
  cfg.width = log.width;
  cfg.height = log.height;
  cfg.frame_hz = log.frame_hz;
  cfg.nav.wall_friction = log.wall_friction;
  validate(cfg);
  auto scene = load_scene(cfg.scene);
  Sim sim(scene, cfg.catheters, cfg.catheter_length_m, cfg.nav);
  Viewer viewer(cfg, *scene, false);  // no clock: every file
  SessionResult res;
  res.log = log;
  Tally tally;
  Snapshot snap;
  std::size_t next = 0;
  auto run_step = [&] {
    StepRecord r = log.steps[next];
    tally.step(sim.apply(r));
    const StepRecord& want = log.steps[next];
    const bool same = r.tip_W.x() == want.tip_W.x() && r.tip_W.y() == want.tip_W.y() && r.tip_W.z() == want.tip_W.z();
    if (!same && res.replay_matched) {
      res.replay_matched = false;
      res.replay_first_mismatch = r.step;
      res.replay_mismatch_log_tip_W = want.tip_W;
      res.replay_mismatch_tip_W = r.tip_W;
    }
    res.log.steps[next] = r;
    ++next;
  };
  const auto t0 = Clock::now();
  for (const FrameRecord& fr : log.frames) {
    while (fr.step >= 0 && static_cast<std::int64_t>(next) <= fr.step) run_step();
    const render::CatheterPose* pose = nullptr;
    if (fr.step >= 0) {
      fill_snapshot(snap, sim.engine(), fr.step);
      pose = &snap.pose;
    }
    tally.render_ms.push_back(viewer.frame(fr, pose, snap.inserted_m, snap.max_wall_force_n));
  }
  while (next < log.steps.size()) run_step();
  viewer.flush();
  finish(res, cfg, tally, sim, viewer, ms_since(t0) * 1e-3, true);
  // a truncated log (the run died) has no hash to compare: its steps' tips are the check
  if (!log.truncated && res.log.trajectory_hash != log.trajectory_hash) res.replay_matched = false;
  return res;
}

std::string replay_verdict(const SessionResult& r) {
  if (r.replay_matched) return "identical to the log, bit for bit";
  if (r.replay_first_mismatch < 0) {
    return "DIFFERS from the log: every step's tip matches, but the trajectory hash does not (a node other "
           "than the tip, or the log's trajectory line, was changed)";
  }
  const Eigen::Vector3d a = r.replay_mismatch_log_tip_W * 1e3;
  const Eigen::Vector3d b = r.replay_mismatch_tip_W * 1e3;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "DIFFERS from the log first at step %lld: tip %.6f %.6f %.6f mm logged, %.6f %.6f %.6f mm replayed "
                "(%.3g mm apart)",
                static_cast<long long>(r.replay_first_mismatch), a.x(), a.y(), a.z(), b.x(), b.y(), b.z(),
                (a - b).norm());
  return buf;
}

std::string summary_json(const SessionConfig& cfg, const Metrics& m, bool replay) {
  using nlohmann::json;
  auto pct = [](const Percentiles& p) { return json{{"n", p.n}, {"p50", p.p50}, {"p99", p.p99}, {"max", p.max}}; };
  json j;
  j["mode"] = replay ? "replay" : "live";
  j["scene"] = cfg.scene;
  j["catheters"] = cfg.catheters;
  j["image"] = {{"width", cfg.width}, {"height", cfg.height}, {"frame_hz", cfg.frame_hz}};
  j["frames"] = m.frames;
  j["pngs"] = m.pngs;
  j["pngs_skipped"] = m.pngs_skipped;
  j["steps"] = m.steps;
  j["duration_s"] = m.duration_s;
  j["metrics"] = {{"fluoro_time_s", m.fluoro_time_s},
                  {"contrast_used_ml", m.contrast_used_ml},
                  {"inserted_final_mm", m.inserted_final_mm},
                  {"inserted_max_mm", m.inserted_max_mm},
                  {"max_wall_force_n", m.max_wall_force_n},
                  {"max_push_force_n", m.max_push_force_n},
                  {"max_twist_torque_mnm", m.max_twist_torque_mnm},
                  {"max_penetration_mm", m.max_penetration_mm},
                  {"steps_not_reached", m.steps_not_reached},
                  {"tip_vessel", m.tip_vessel},
                  {"tip_vessels_visited", m.tip_vessels_visited}};
  j["timing_ms"] = {{"step", pct(m.step_ms)}, {"render", pct(m.render_ms)}, {"rig_to_pixels", pct(m.latency_ms)},
                    {"pedal_to_frame", pct(m.pedal_ms)}};
  if (!replay) j["pedal_frames_late_max"] = m.pedal_frames_max;
  if (m.have_link) {
    const auto& l = m.link;
    j["link"] = {{"state", rig::link_state_name(l.state)}, {"frames", l.frames}, {"lost", l.lost}, {"gaps", l.gaps},
                 {"crc_errors", l.crc_errors}, {"errors", l.errors()}, {"stalls", l.stalls}, {"connects", l.connects},
                 {"disconnects", l.disconnects}, {"queue_overflows", l.queue_overflows},
                 {"frames_per_s", l.frames_per_s}, {"rtt_us", l.rtt_us}, {"consumer_latency_us", l.consumer_latency_us},
                 {"port", l.port_name}};
    j["rig_status"] = {{"bits", m.rig_status_seen}, {"words", rig::describe_status(m.rig_status_seen)}};
    if (!m.calibration_problem.empty()) j["calibration_problem"] = m.calibration_problem;
  }
  return j.dump(2);
}

const char* demo_script() {
  // <duration_s> <insertion_mm_per_s> <twist_deg_per_s> [pedals]; the Berenstein from the right
  // femoral sheath (20 mm out at the start): up the iliac and the aorta at 30 mm/s to the arch
  // top (500 mm inserted), an aortogram from there, on into the left subclavian (+40 mm), a
  // selective run, then the pedal comes up (last image hold)
  return "# right femoral -> iliac -> aorta -> arch -> left subclavian\n"
         "1.0 0 0 f\n"
         "16.0 30 0 f\n"
         "0.8 0 0 f\n"
         "1.4 0 0 fc\n"
         "2.6 0 0 f\n"
         "2.0 20 0 f\n"
         "0.8 0 0 f\n"
         "1.2 0 0 fc\n"
         "2.5 0 0 f\n"
         "1.0 0 0 -\n";
}

}  // namespace cathlab::session
