// cathlab run — the trainer: the rig (or the built-in simulated rig) drives the navigation
// engine in real time, the fluoroscope shows it in a window, or headless as PNG frames plus a
// JSON summary and a session log that replays exactly (cathlab_session does the work).
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "cathlab/present/presenter.hpp"
#include "cathlab/rig/calibration_io.hpp"
#include "cathlab/rig/link.hpp"
#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/rig/status_text.hpp"
#include "cathlab/session/log.hpp"
#include "cathlab/session/session.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

const char* kUsage =
    "usage: cathlab run [--scene FILE|builtin:NAME] [--catheter NAME[,NAME...]] [--port P | --simulated]\n"
    "                   [--script MOVES] [--calibration FILE] [--headless] [--frames N] [--out DIR]\n"
    "                   [--size PX] [--fps HZ] [--every K] [--keep-every-png] [--fluoro] [--instructor]\n"
    "                   [--friction MU] [--baud B] [--force-calibration] [--replay LOG]\n"
    "  --scene        vessel scene (default builtin:aortic_arch_I, right femoral access)\n"
    "  --catheter     catheter(s) by library name or file, the first loaded; N cycles\n"
    "                 (default berenstein,cobra_c2,vertebral,straight; data/catheters/)\n"
    "  --port         a real rig (serial port or pty); default: the built-in simulated rig on a pty\n"
    "  --baud B       the port's line rate (default: the F411 box's, 3000000; USB-CDC ignores it)\n"
    "  --script       motion script for the simulated rig (lines: <s> <mm/s> <deg/s> [f|c|fc|-]);\n"
    "                 default: the built-in demo (femoral access up the aorta into the arch)\n"
    "  --headless     no window (also when $DISPLAY is unset): PNG frames + summary.json + session.log\n"
    "  --frames N     stop after N frames, a whole number; 0 = until Ctrl-C (window: until Esc)\n"
    "                 (headless default: the script's length; with --port, 30 s of frames)\n"
    "  --out DIR      output directory (default out/run)\n"
    "  --keep-every-png  hold the frames for a PNG writer 32 files behind (default: skip that file,\n"
    "                 counted; --replay DIR/session.log regenerates every frame bit for bit)\n"
    "  --fluoro       x-ray on without a pedal\n"
    "  --instructor   second panel: 3D view of vessels and catheter (window and PNGs twice as wide)\n"
    "  --friction MU  catheter-wall Coulomb friction (default 0: frictionless, as the paper;\n"
    "                 docs/nav.md \"Friction\"); the session log keeps it for --replay\n"
    "  --force-calibration  use a --calibration file calibrate flagged bad or made on another box\n"
    "                 (refused by default; the run says which and why)\n"
    "  --replay LOG   replay a session log (no rig, no clock): same trajectory bit for bit; the scene,\n"
    "                 catheters, image and friction come from the log (--scene etc. are refused)\n"
    "keys (window): F/Space fluoro, C contrast, R roadmap, arrows C-arm, =/- zoom, PgUp/PgDn table,\n"
    "               N next catheter, Backspace reset, W/S push/pull, Esc quit\n";

std::atomic<bool> g_quit{false};
void on_signal(int) { g_quit.store(true); }

session::Command to_command(present::Action a) {
  using present::Action;
  using session::Command;
  switch (a) {
    case Action::kQuit: return Command::kQuit;
    case Action::kFluoroPedal: return Command::kFluoroPedal;
    case Action::kContrast: return Command::kContrast;
    case Action::kToggleRoadmap: return Command::kToggleRoadmap;
    case Action::kLao: return Command::kLao;
    case Action::kRao: return Command::kRao;
    case Action::kCranial: return Command::kCranial;
    case Action::kCaudal: return Command::kCaudal;
    case Action::kZoomIn: return Command::kZoomIn;
    case Action::kZoomOut: return Command::kZoomOut;
    case Action::kTableHead: return Command::kTableHead;
    case Action::kTableFoot: return Command::kTableFoot;
    case Action::kNextCatheter: return Command::kNextCatheter;
    case Action::kReset: return Command::kReset;
    case Action::kAdvance: return Command::kAdvance;
    case Action::kRetract: return Command::kRetract;
  }
  return Command::kQuit;
}

// the SDL window as the session's front end; Ctrl-C also quits
class Window final : public session::FrontEnd {
 public:
  Window(int w, int h) : win_("cathlab run", w, h) {}
  void show(const render::Image& img) override { win_.show(img); }
  std::vector<session::UserInput> poll() override {
    std::vector<session::UserInput> out;
    for (const auto& ev : win_.poll()) out.push_back({to_command(ev.action), ev.pressed});
    if (g_quit.load()) out.push_back({session::Command::kQuit, true});
    return out;
  }
  std::string driver() const { return win_.driver(); }

 private:
  present::Presenter win_;
};

// headless: only Ctrl-C
class Headless final : public session::FrontEnd {
 public:
  void show(const render::Image&) override {}
  std::vector<session::UserInput> poll() override {
    if (g_quit.load()) return {{session::Command::kQuit, true}};
    return {};
  }
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a <= s.size()) {
    const std::size_t b = s.find(',', a);
    const std::string part = s.substr(a, b == std::string::npos ? std::string::npos : b - a);
    if (!part.empty()) out.push_back(part);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

void print_result(const session::SessionResult& r, const session::SessionConfig& cfg) {
  const auto& m = r.metrics;
  std::printf("run: %lld frames (%lld PNG) at %dx%d, %lld engine steps in %.1f s\n", static_cast<long long>(m.frames),
              static_cast<long long>(m.pngs), cfg.width, cfg.height, static_cast<long long>(m.steps), m.duration_s);
  std::printf("  inserted        final %.1f mm, max %.1f mm; tip in %s\n", m.inserted_final_mm, m.inserted_max_mm,
              m.tip_vessel.empty() ? "(outside)" : m.tip_vessel.c_str());
  std::printf("  visited        ");
  for (const auto& v : m.tip_vessels_visited) std::printf(" %s", v.c_str());
  std::printf("\n  fluoro          %.1f s, contrast %.1f mL, max wall force %.3f N, max penetration %.3f mm\n",
              m.fluoro_time_s, m.contrast_used_ml, m.max_wall_force_n, m.max_penetration_mm);
  std::printf("  hand            max push %.3f N, max twist torque %.3f mN m\n", m.max_push_force_n,
              m.max_twist_torque_mnm);
  std::printf("  step            p50 %.3f ms  p99 %.3f ms  max %.3f ms  (%lld not reached, retried)\n", m.step_ms.p50,
              m.step_ms.p99, m.step_ms.max, static_cast<long long>(m.steps_not_reached));
  std::printf("  image           p50 %.2f ms  p99 %.2f ms\n", m.render_ms.p50, m.render_ms.p99);
  if (m.pedal_ms.n > 0)
    std::printf("  pedal->frame    p50 %.1f ms  max %.1f ms  (%lld changes, at most %lld frames late)\n", m.pedal_ms.p50,
                m.pedal_ms.max, static_cast<long long>(m.pedal_ms.n), static_cast<long long>(m.pedal_frames_max));
  if (m.pngs_skipped > 0)
    std::printf("  PNG skipped     %lld frames (writer behind; --replay of the session log writes them all)\n",
                static_cast<long long>(m.pngs_skipped));
  if (m.latency_ms.n > 0)
    std::printf("  rig->pixels     p50 %.1f ms  p99 %.1f ms  (%lld samples)\n", m.latency_ms.p50, m.latency_ms.p99,
                static_cast<long long>(m.latency_ms.n));
  if (m.have_link) std::printf("  rig status      %s\n", rig::describe_status(m.rig_status_seen).c_str());
  if (!m.calibration_problem.empty()) std::printf("  calibration     %s\n", m.calibration_problem.c_str());
  if (m.have_link)
    std::printf("  link            %llu frames, %llu lost, %llu errors, %llu connects, %.0f frames/s\n",
                static_cast<unsigned long long>(m.link.frames), static_cast<unsigned long long>(m.link.lost),
                static_cast<unsigned long long>(m.link.errors()), static_cast<unsigned long long>(m.link.connects),
                m.link.frames_per_s);
  if (!r.summary_path.empty()) std::printf("  summary         %s\n", r.summary_path.c_str());
  if (!r.log_path.empty()) std::printf("  session log     %s\n", r.log_path.c_str());
  if (!cfg.out_dir.empty() && m.pngs > 0) std::printf("  frames          %s/frame_NNNNN.png\n", cfg.out_dir.c_str());
}

}  // namespace

int run_main(int argc, char** argv) {
  session::SessionConfig cfg;
  std::string port, script_path, cal_path, replay_path;
  bool headless = std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr;
  bool simulated = false, frames_given = false;
  int baud = rig::kDefaultBaud;
  bool force_calibration = false;
  std::vector<std::string> live_only;  // options a replay cannot honour (it takes them from the log)
  cfg.out_dir = "";
  std::string out_dir = "out/run";
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(std::string("run: ") + a + " needs " + what);
      return argv[++i];
    };
    auto number = [&](const char* what) {
      const std::string s = value(what);
      char* end = nullptr;
      const double d = std::strtod(s.c_str(), &end);
      if (end == s.c_str() || *end) throw std::invalid_argument("run: " + a + ": not a number: '" + s + "'");
      return d;
    };
    // a count: a whole number in [lo, hi], or an error naming the option
    auto whole = [&](const char* what, double lo, double hi) {
      const double d = number(what);
      if (d != std::floor(d) || d < lo || d > hi) {
        throw std::invalid_argument("run: " + a + " must be a whole number in [" + std::to_string(static_cast<long long>(lo)) +
                                    ", " + std::to_string(static_cast<long long>(hi)) + "], not " + argv[i]);
      }
      return d;
    };
    for (const char* o : {"--scene", "--catheter", "--port", "--simulated", "--script", "--calibration", "--size",
                          "--fps", "--friction", "--baud"}) {
      if (a == o) live_only.push_back(a);
    }
    try {
      if (a == "--scene") cfg.scene = value("a scene");
      else if (a == "--catheter") cfg.catheters = split(value("a catheter name"));
      else if (a == "--port") port = value("a port");
      else if (a == "--simulated") simulated = true;
      else if (a == "--script") script_path = value("a script file");
      else if (a == "--calibration") cal_path = value("a calibration file");
      else if (a == "--force-calibration") force_calibration = true;
      else if (a == "--headless") headless = true;
      else if (a == "--frames") { cfg.frames = static_cast<std::int64_t>(whole("a count", 0, 1e12)); frames_given = true; }
      else if (a == "--out") out_dir = value("a directory");
      else if (a == "--size") cfg.width = cfg.height = static_cast<int>(whole("pixels", 16, 8192));
      else if (a == "--fps") cfg.frame_hz = number("a rate");
      else if (a == "--every") cfg.png_every = static_cast<int>(whole("a count", 0, 1e9));
      else if (a == "--baud") baud = static_cast<int>(whole("a baud rate", 1, 1e8));
      else if (a == "--fluoro") cfg.always_fluoro = true;
      else if (a == "--keep-every-png") cfg.keep_every_png = true;
      else if (a == "--instructor") cfg.instructor = true;
      else if (a == "--replay") replay_path = value("a session log");
      else if (a == "--friction") cfg.nav.wall_friction = number("a friction coefficient");
      else if (a == "--help" || a == "-h") { std::printf("%s", kUsage); return 0; }
      else { std::fprintf(stderr, "run: unknown option '%s'\n%s", a.c_str(), kUsage); return 2; }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
  }
  if (!port.empty() && simulated) {
    std::fprintf(stderr, "run: --port and --simulated exclude each other\n");
    return 2;
  }
  if (!replay_path.empty() && !live_only.empty()) {
    std::string names;
    for (const auto& o : live_only) names += (names.empty() ? "" : ", ") + o;
    std::fprintf(stderr, "run: --replay takes the scene, catheters, image, friction and rig from the log; %s cannot be "
                 "combined with it\n", names.c_str());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (!replay_path.empty()) {
      cfg.out_dir = out_dir;
      const session::SessionLog log = session::read_log(replay_path, true);
      if (log.truncated)
        std::printf("run: %s has no trajectory line (the run died): replaying its %zu steps, checked step by step\n",
                    replay_path.c_str(), log.steps.size());
      const auto r = session::run_replay(log, cfg);
      print_result(r, cfg);
      std::printf("  replay          %s (%zu steps, trajectory %016llx)\n", session::replay_verdict(r).c_str(),
                  log.steps.size(), static_cast<unsigned long long>(r.log.trajectory_hash));
      return r.replay_matched ? 0 : 1;
    }
    if (headless) cfg.out_dir = out_dir;
    // the rig: a real port, or the built-in simulated rig on a pty
    std::unique_ptr<rig::SimRig> sim;
    // without a file: the connected box's nominal scales (from its DeviceInfo, taken by the
    // tracker at connect); a file calibrate flagged bad is refused here, one made on another box
    // is not used by the tracker (it falls back to the box's nominal scales and says why)
    rig::Calibration cal = cal_path.empty() ? rig::nominal_until_connected() : rig::load_calibration(cal_path);
    cal.force = force_calibration;
    if (const std::string why = rig::calibration_problem(cal, 0); !why.empty()) {
      if (!force_calibration) throw std::runtime_error(why);
      std::printf("run: warning: %s (used: --force-calibration)\n", why.c_str());
    }
    rig::PortSpec spec;
    if (port.empty()) {
      rig::SimRigConfig sc;
      // a symlink that follows the pty across simulated unplugs (cathlab rig simulate can't reach
      // this one, but a fault injected in-process would)
      sc.symlink = "/tmp/cathlab-run-rig-" + std::to_string(::getpid());
      sim = std::make_unique<rig::SimRig>(sc);
      const rig::Calibration nominal = rig::nominal_calibration(rig::device_info(sc.device));
      const auto segments = script_path.empty() ? rig::parse_motion_script(session::demo_script(), "builtin demo script")
                                                : rig::load_motion_script(script_path);
      auto motion = std::make_shared<rig::ScriptMotion>(segments, nominal.insertion.scale, nominal.twist.scale);
      if (headless && !frames_given) cfg.frames = static_cast<std::int64_t>(motion->duration_s() * cfg.frame_hz) + 1;
      sim->set_motion(motion);
      sim->start();
      spec.path = sim->port_path();
      spec.kind = rig::PortKind::kPosix;
      cfg.simulated_rig = true;
      std::printf("run: simulated rig on %s, %s, %.1f s\n", spec.path.c_str(),
                  script_path.empty() ? "built-in demo script" : script_path.c_str(), motion->duration_s());
      if (cal_path.empty()) std::printf("run: calibration: %s\n", rig::describe_calibration(nominal).c_str());
    } else {
      spec.path = port;
      spec.baud = baud;
      cfg.simulated_rig = false;
      // a port that is not there is a typo or an unplugged box: say so now, not after a run of
      // empty frames (an unplug during the run is survived and reconnected)
      try {
        rig::open_port(spec);
      } catch (const rig::PortError& e) {
        std::fprintf(stderr, "run: %s (is the box plugged in? without --port, run uses its simulated rig)\n", e.what());
        return 1;
      }
      if (headless && !frames_given) cfg.frames = static_cast<std::int64_t>(30 * cfg.frame_hz);
    }
    // the device's sticky status in words whenever it changes (the rig thread is the one caller)
    cfg.on_rig = [shown = std::uint32_t{0}](const rig::RigState& rs) mutable {
      if (rs.status == shown) return;
      shown = rs.status;
      std::printf("run: rig status %s\n", rig::describe_status(rs.status).c_str());
      std::fflush(stdout);
    };
    cfg.on_calibration_problem = [](const std::string& why) {
      std::printf("run: calibration: %s\n", why.empty() ? "the file is in use" : why.c_str());
      std::fflush(stdout);
    };
    if (!cal_path.empty()) std::printf("run: calibration: %s\n", rig::describe_calibration(cal).c_str());
    else if (!sim) std::printf("run: calibration: nominal from the DeviceInfo of the box that connects\n");
    rig::LinkConfig lc;
    lc.open = rig::port_opener(spec);
    rig::Link link(lc);
    session::SessionResult r;
    if (headless) {
      Headless fe;
      r = session::run_live(cfg, link, cal, &fe);
    } else {
      Window fe(cfg.instructor ? 2 * cfg.width : cfg.width, cfg.height);
      std::printf("run: window %dx%d on SDL driver '%s'\n", cfg.width, cfg.height, fe.driver().c_str());
      if (!frames_given) cfg.frames = 0;
      r = session::run_live(cfg, link, cal, &fe);
    }
    if (sim) sim->stop();
    print_result(r, cfg);
    if (r.metrics.have_link && r.metrics.link.frames == 0) {
      std::fprintf(stderr, "run: no frames from the rig on %s%s%s\n", spec.path.c_str(),
                   r.metrics.link.last_error.empty() ? "" : ": ", r.metrics.link.last_error.c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace cathlab::app
