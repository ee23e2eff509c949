// cathlab rig — tools for the people who build, wire and calibrate the box:
//   list       serial ports, with the rig's USB bridges marked
//   simulate   a simulated rig on a pty (keyboard / script / recording, fault injection)
//   monitor    live counts, mm, rad, rate and errors of a rig
//   calibrate  guided encoder calibration → calibration file
//   record     rig samples with host timestamps → recording file
//   replay     a recording → trajectory (deterministic, bit for bit)
//   emulate    the firmware's bench image under qemu, on a pty
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cathlab/rig/calibration.hpp"
#include "cathlab/rig/calibration_io.hpp"
#include "cathlab/rig/calibration_pass.hpp"
#include "cathlab/rig/index_check.hpp"
#include "cathlab/rig/link.hpp"
#include "cathlab/rig/motion.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/recording.hpp"
#include "cathlab/rig/rig_state.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/rig/status_text.hpp"
#include "cathlab/wire/protocol_version.hpp"
#include "command.hpp"

namespace cathlab::app {
namespace {

using namespace cathlab::rig;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

void install_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

// tiny option reader: --name value / --flag; unknown options are an error
class Args {
 public:
  Args(int argc, char** argv) : v_(argv, argv + argc) {}
  bool flag(const char* name) {
    for (std::size_t i = 0; i < v_.size(); ++i) {
      if (v_[i] == name) {
        v_.erase(v_.begin() + static_cast<std::ptrdiff_t>(i));
        return true;
      }
    }
    return false;
  }
  std::string str(const char* name, const std::string& dflt = "") {
    for (std::size_t i = 0; i + 1 < v_.size(); ++i) {
      if (v_[i] == name) {
        std::string s = v_[i + 1];
        v_.erase(v_.begin() + static_cast<std::ptrdiff_t>(i), v_.begin() + static_cast<std::ptrdiff_t>(i) + 2);
        return s;
      }
    }
    return dflt;
  }
  double num(const char* name, double dflt) {
    const std::string s = str(name);
    if (s.empty()) return dflt;
    char* end = nullptr;
    const double d = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') throw std::invalid_argument(std::string(name) + ": not a number: '" + s + "'");
    return d;
  }
  // positional arguments left (call after all options were taken)
  std::vector<std::string> rest() {
    for (const auto& a : v_) {
      if (a.rfind("--", 0) == 0) throw std::invalid_argument("unknown option " + a);
    }
    return v_;
  }

 private:
  std::vector<std::string> v_;
};

PortSpec port_spec(Args& a) {
  PortSpec s;
  s.path = a.str("--port");
  s.baud = static_cast<int>(a.num("--baud", kDefaultBaud));
  if (a.flag("--posix")) s.kind = PortKind::kPosix;
  if (a.flag("--serial")) s.kind = PortKind::kSerial;
  return s;
}

// --calibration FILE [--force-calibration], or `nominal` without a file. A file calibrate
// flagged bad is refused here (before any box is known) unless forced; one made on another box
// is refused by the tool once it knows the box (calibration_problem).
Calibration calibration_arg(Args& a, const Calibration& nominal) {
  const std::string path = a.str("--calibration");
  const bool force = a.flag("--force-calibration");
  if (path.empty()) return nominal;
  Calibration c = load_calibration(path);
  c.force = force;
  if (const std::string why = calibration_problem(c, 0); !why.empty() && !force) throw std::runtime_error(why);
  return c;
}


// raw, non-blocking-ish terminal for single key presses; restored on destruction
class RawTerminal {
 public:
  RawTerminal() {
    if (!::isatty(STDIN_FILENO) || ::tcgetattr(STDIN_FILENO, &old_) != 0) return;
    termios t = old_;
    t.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &t) == 0;
  }
  ~RawTerminal() {
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &old_);
  }
  bool active() const { return active_; }
  int key(int timeout_ms) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return -1;
    unsigned char c = 0;
    return ::read(STDIN_FILENO, &c, 1) == 1 ? c : -1;
  }

 private:
  termios old_{};
  bool active_{false};
};

void print_stats_line(const LinkStats& st, const RigState& rs, bool tty) {
  std::printf("%s%-11s seq %10u  ins %11lld cnt %9.2f mm  twist %9lld cnt %8.3f rad  in 0x%x st 0x%02x  %6.0f fr/s  "
              "lost %llu/%llu gaps  err %llu (crc %llu)  rtt %.0f us%s",
              tty ? "\r" : "", link_state_name(st.state), rs.seq, static_cast<long long>(rs.insertion_counts),
              rs.insertion.value, static_cast<long long>(rs.twist_counts), rs.twist.value, rs.inputs, rs.status,
              st.frames_per_s, static_cast<unsigned long long>(st.lost), static_cast<unsigned long long>(st.gaps),
              static_cast<unsigned long long>(st.errors()), static_cast<unsigned long long>(st.crc_errors), st.rtt_us,
              tty ? "   " : "\n");
  std::fflush(stdout);
}

// ---------------------------------------------------------------- list
int cmd_list() {
  const auto ports = list_serial_ports();
  if (ports.empty()) std::printf("no serial ports (ptys are not listed: pass them with --port)\n");
  for (const auto& p : ports) {
    std::printf("%-20s %-36s", p.name.c_str(), p.description.c_str());
    if (p.usb_vid >= 0) std::printf(" usb %04x:%04x", p.usb_vid, p.usb_pid);
    if (p.bridge != nullptr) std::printf("  <- rig bridge (%s)", p.bridge);
    std::printf("\n");
  }
  return 0;
}

// ---------------------------------------------------------------- simulate
int cmd_simulate(Args& a) {
  SimRigConfig cfg;
  cfg.symlink = a.str("--link");
  cfg.device.rate_hz = static_cast<std::uint32_t>(a.num("--rate", 1000));
  cfg.device.protocol_version = static_cast<std::uint32_t>(a.num("--protocol", wire::kProtocolVersion));
  cfg.faults.drop_probability = a.num("--drop", 0.0);
  cfg.faults.corrupt_probability = a.num("--corrupt", 0.0);
  cfg.faults.seed = static_cast<std::uint64_t>(a.num("--seed", 1));
  const std::string script = a.str("--script");
  const std::string rec = a.str("--replay");
  const bool still = a.flag("--still");
  const bool loop = a.flag("--loop");
  const double duration = a.num("--duration", 0.0);
  const double wheel_mm = a.num("--wheel-mm", cfg.device.insertion_wheel_diameter_um / 1000.0);
  cfg.device.insertion_counts_per_rev =
      static_cast<std::uint32_t>(a.num("--insertion-cpr", cfg.device.insertion_counts_per_rev));
  cfg.device.twist_counts_per_rev = static_cast<std::uint32_t>(a.num("--twist-cpr", cfg.device.twist_counts_per_rev));
  a.rest();
  if (!(wheel_mm > 0.0 && wheel_mm < 1000.0)) throw std::invalid_argument("--wheel-mm: must be in (0, 1000) mm");
  cfg.device.insertion_wheel_diameter_um = static_cast<std::uint32_t>(std::llround(wheel_mm * 1000.0));

  SimRig sim(cfg);
  // the scales a host without a calibration file will use: the simulated box's own DeviceInfo
  const Calibration nominal = nominal_calibration(device_info(cfg.device));
  if (!script.empty()) {
    sim.set_motion(std::make_shared<ScriptMotion>(load_motion_script(script), nominal.insertion.scale,
                                                  nominal.twist.scale, loop));
  } else if (!rec.empty()) {
    sim.set_motion(std::make_shared<RecordedMotion>(read_recording(rec).samples, loop));
  } else if (!still) {
    sim.set_motion(std::make_shared<DemoMotion>());
  }
  install_signals();
  sim.start();
  std::printf("simulated rig on %s  (rate %u Hz, protocol %u; %u / %u counts per rev, wheel %.2f mm)\n",
              sim.port_path().c_str(), cfg.device.rate_hz, cfg.device.protocol_version,
              cfg.device.insertion_counts_per_rev, cfg.device.twist_counts_per_rev, wheel_mm);
  std::printf("connect with: cathlab rig monitor --port %s\n", sim.port_path().c_str());
  RawTerminal term;
  if (term.active()) {
    std::printf("keys: w/s push/pull 1 mm (W/S 10 mm), a/d twist -/+ 10 deg, 1/2 pedals, "
                "x stall 0.5 s, u unplug 1 s, c toggle 5%% corruption, k toggle 1%% drops, g garbage, r reset, q quit\n");
  }
  std::fflush(stdout);
  const auto mm = [&](double v) { return static_cast<std::int64_t>(std::llround(v / nominal.insertion.scale)); };
  const auto deg = [&](double v) {
    return static_cast<std::int64_t>(std::llround(v * std::numbers::pi / 180.0 / nominal.twist.scale));
  };
  std::uint32_t pedals = 0;
  FaultConfig faults = cfg.faults;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  while (!g_stop.load()) {
    const int k = term.active() ? term.key(50) : -1;
    if (!term.active()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    switch (k) {
      case 'w': sim.step(mm(1), 0, 20); break;
      case 's': sim.step(-mm(1), 0, 20); break;
      case 'W': sim.step(mm(10), 0, 100); break;
      case 'S': sim.step(-mm(10), 0, 100); break;
      case 'a': sim.step(0, -deg(10), 20); break;
      case 'd': sim.step(0, deg(10), 20); break;
      case '1': pedals ^= cathlab_rig_InputBit_INPUT_PEDAL_FLUORO; sim.set_inputs(pedals); break;
      case '2': pedals ^= cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST; sim.set_inputs(pedals); break;
      case 'x': sim.stall(500); break;
      case 'u': sim.unplug(1000, true); break;
      case 'c': faults.corrupt_probability = faults.corrupt_probability > 0 ? 0.0 : 0.05; sim.set_faults(faults); break;
      case 'k': faults.drop_probability = faults.drop_probability > 0 ? 0.0 : 0.01; sim.set_faults(faults); break;
      case 'g': sim.garbage(200); break;
      case 'r': sim.reset_device(); break;
      case 'q': g_stop.store(true); break;
      default: break;
    }
    const auto now = std::chrono::steady_clock::now();
    if (duration > 0 && now - t0 > std::chrono::duration<double>(duration)) break;
    if (now - last_print > std::chrono::seconds(1)) {
      last_print = now;
      const SimRigStats s = sim.stats();
      std::printf("%sframes %llu sent %llu dropped %llu corrupted %llu stalled %llu unplugged %llu overflow %llu "
                  "commands %llu%s",
                  term.active() ? "\r" : "", static_cast<unsigned long long>(s.frames),
                  static_cast<unsigned long long>(s.sent), static_cast<unsigned long long>(s.dropped),
                  static_cast<unsigned long long>(s.corrupted), static_cast<unsigned long long>(s.stalled),
                  static_cast<unsigned long long>(s.unplugged), static_cast<unsigned long long>(s.tx_overflow),
                  static_cast<unsigned long long>(s.commands), term.active() ? "  " : "\n");
      std::fflush(stdout);
    }
  }
  sim.stop();
  std::printf("\n");
  return 0;
}

// ---------------------------------------------------------------- monitor
void print_device(const LinkStats& st, bool tty) {
  const wire::DeviceInfo& d = st.info;
  std::printf("%s%s: %s firmware %s protocol %u, uid %08x, %u/%u counts per rev, wheel %.3f mm, twist pulleys %u:%u, "
              "rate %u Hz (%u..%u)\n",
              tty ? "\r" : "", st.port_name.c_str(), d.board_id, d.firmware_version, d.protocol_version, d.device_uid,
              d.insertion_counts_per_rev, d.twist_counts_per_rev, d.insertion_wheel_diameter_um / 1000.0,
              d.twist_sleeve_teeth, d.twist_encoder_teeth, d.sample_rate_hz, d.min_rate_hz, d.max_rate_hz);
  if (st.status_at_connect != 0) {
    std::printf("device reported at connect: %s (0x%02x; cleared, frames show this session's)\n",
                describe_status(st.status_at_connect).c_str(), st.status_at_connect);
  }
}

// the calibration asked for, naming the connected box for nominal scales (a file the tracker
// refuses is reported apart)
std::string calibration_line(const RigTracker& t, const LinkStats& st) {
  if (t.requested().source == CalibrationSource::kNominal && st.have_info) {
    return describe_calibration(nominal_calibration(st.info));
  }
  return describe_calibration(t.requested());
}

int cmd_monitor(Args& a) {
  LinkConfig lc;
  lc.open = port_opener(port_spec(a));
  lc.rate_hz = static_cast<std::uint32_t>(a.num("--rate", 1000));
  RigTracker tracker(calibration_arg(a, nominal_until_connected()));
  const double duration = a.num("--duration", 0.0);
  a.rest();
  install_signals();
  Link link(lc);
  link.start();
  IndexChecker index;
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  std::uint64_t connects_shown = 0;
  std::uint32_t status_shown = 0;
  std::uint64_t pulses_shown = 0;
  std::string last_error;
  std::string problem_shown;
  int rc = -1;
  while (!g_stop.load() && rc < 0) {
    RigSample s;
    while (link.pop(s)) {
      tracker.apply(s);
      index.apply(s);
    }
    const auto now = std::chrono::steady_clock::now();
    if (duration > 0 && now - t0 > std::chrono::duration<double>(duration)) break;
    const LinkStats st = link.stats();
    // every connect (a restarted or another box too): what it is, what it had set, the scales
    if (st.have_info && st.connects != connects_shown) {
      connects_shown = st.connects;
      print_device(st, tty);
      std::printf("calibration: %s\n", calibration_line(tracker, st).c_str());
      index.set_counts_per_rev(st.info.insertion_counts_per_rev, st.info.twist_counts_per_rev);
    }
    // a file from another box: refused unless forced (then said once per change)
    if (tracker.problem() != problem_shown) {
      problem_shown = tracker.problem();
      if (!problem_shown.empty() && !tracker.requested().force) {
        std::fprintf(stderr, "%smonitor: refused: %s\n", tty ? "\r" : "",
                     calibration_problem(tracker.requested(), st.info.device_uid).c_str());
        rc = 2;
        break;
      }
      if (!problem_shown.empty()) std::printf("%swarning: calibration %s\n", tty ? "\r" : "", problem_shown.c_str());
    }
    const RigState& rs = tracker.state();
    if (rs.valid && rs.status != status_shown) {
      status_shown = rs.status;
      std::printf("%sstatus 0x%02x: %s\n", tty ? "\r" : "", rs.status, describe_status(rs.status).c_str());
    }
    if (now - last_print > std::chrono::milliseconds(tty ? 100 : 1000)) {
      last_print = now;
      const std::uint64_t pulses = index.insertion().pulses + index.twist().pulses;
      if (pulses != pulses_shown) {
        pulses_shown = pulses;
        std::printf("%sindex  insertion: %s\n       twist:     %s\n", tty ? "\r" : "",
                    describe_index(index.insertion(), index.config().insertion_counts_per_rev).c_str(),
                    describe_index(index.twist(), index.config().twist_counts_per_rev).c_str());
      }
      print_stats_line(st, rs, tty);
    }
    // errors as they happen, not at the display rate
    if (st.last_error != last_error) {
      last_error = st.last_error;
      if (!last_error.empty()) std::printf("%s%s\n", tty ? "\r" : "", last_error.c_str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  link.stop();
  if (rc >= 0) return rc;
  const LinkStats st = link.stats();
  std::printf("\n%llu frames, %llu lost in %llu gaps, %llu crc, %llu cobs, %llu framing, %llu decode errors, "
              "%llu stalls, %llu connects, %llu disconnects; consumer latency %.1f us\n",
              static_cast<unsigned long long>(st.frames), static_cast<unsigned long long>(st.lost),
              static_cast<unsigned long long>(st.gaps), static_cast<unsigned long long>(st.crc_errors),
              static_cast<unsigned long long>(st.cobs_errors), static_cast<unsigned long long>(st.framing_errors),
              static_cast<unsigned long long>(st.decode_errors), static_cast<unsigned long long>(st.stalls),
              static_cast<unsigned long long>(st.connects), static_cast<unsigned long long>(st.disconnects),
              st.consumer_latency_us);
  std::printf("index  insertion: %s\n       twist:     %s\n",
              describe_index(index.insertion(), index.config().insertion_counts_per_rev).c_str(),
              describe_index(index.twist(), index.config().twist_counts_per_rev).c_str());
  if (st.frames == 0) std::printf("no frames: %s\n", why_no_samples(st).c_str());
  return st.frames > 0 ? 0 : 1;
}

// ---------------------------------------------------------------- record
int cmd_record(Args& a) {
  LinkConfig lc;
  lc.open = port_opener(port_spec(a));
  lc.rate_hz = static_cast<std::uint32_t>(a.num("--rate", 1000));
  const std::string out = a.str("--out");
  const double duration = a.num("--duration", 0.0);
  const double frames = a.num("--frames", 0.0);
  a.rest();
  if (out.empty()) throw std::invalid_argument("--out FILE is required");
  if (frames < 0 || frames != std::floor(frames)) throw std::invalid_argument("--frames: must be a whole number >= 0");
  RecordingWriter w(out);
  install_signals();
  Link link(lc);
  link.start();
  std::printf("recording to %s (Ctrl-C to stop)\n", out.c_str());
  std::fflush(stdout);
  record(link, w, {static_cast<std::uint64_t>(frames), duration, &g_stop});
  const LinkStats st = link.stats();  // before stop(): the state it was in is the reason
  link.stop();
  if (st.have_info) {
    std::printf("device: %s uid %08x, %u/%u counts per rev (in the file's header)\n", st.info.board_id,
                st.info.device_uid, st.info.insertion_counts_per_rev, st.info.twist_counts_per_rev);
  }
  std::printf("%llu samples written; link: %llu lost in %llu gaps, %llu errors\n",
              static_cast<unsigned long long>(w.count()), static_cast<unsigned long long>(st.lost),
              static_cast<unsigned long long>(st.gaps), static_cast<unsigned long long>(st.errors()));
  if (w.count() == 0) std::fprintf(stderr, "record: no samples: %s\n", why_no_samples(st).c_str());
  return w.count() > 0 ? 0 : 1;
}

// ---------------------------------------------------------------- replay
// exit codes: 0 replayed, 2 bad input (unreadable file, refused calibration), 3 replayed but
// the recording is damaged (every issue printed with its line)
int cmd_replay(Args& a) {
  const std::string cal_path = a.str("--calibration");
  const bool force = a.flag("--force-calibration");
  const std::string out = a.str("--out");
  const auto pos = a.rest();
  if (pos.size() != 1) {
    throw std::invalid_argument("usage: cathlab rig replay FILE [--calibration F [--force-calibration]] [--out TRAJ]");
  }
  const Recording rec = read_recording(pos[0]);
  for (const auto& w : rec.warnings) std::fprintf(stderr, "%s:%d: warning: %s\n", pos[0].c_str(), w.line, w.what.c_str());
  Calibration cal = recording_nominal(rec);
  if (!cal_path.empty()) {
    cal = load_calibration(cal_path);
    cal.force = force;
    const std::uint32_t uid = rec.devices.empty() ? 0 : rec.devices.front().device_uid;
    if (const std::string why = calibration_problem(cal, uid); !why.empty()) {
      if (!force) throw std::runtime_error(why + " (the recording's box: " + pos[0] + ")");
      std::fprintf(stderr, "replay: warning: %s\n", why.c_str());
    }
  }
  std::printf("calibration: %s\n", describe_calibration(cal).c_str());
  const auto& samples = rec.samples;
  const auto traj = replay(samples, cal);
  if (!out.empty()) {
    FILE* f = std::fopen(out.c_str(), "w");
    if (f == nullptr) throw std::runtime_error(out + ": cannot write");
    std::fprintf(f, "# seq t_us insertion_mm twist_rad inputs\n");
    // %a keeps every bit of the doubles: equal files mean an equal trajectory
    for (const auto& p : traj) {
      std::fprintf(f, "%u %llu %a %a %u\n", p.seq, static_cast<unsigned long long>(p.t_us), p.insertion_mm,
                   p.twist_rad, p.inputs);
    }
    std::fclose(f);
  }
  double lo = 0.0;
  double hi = 0.0;
  for (const auto& p : traj) {
    lo = std::min(lo, p.insertion_mm);
    hi = std::max(hi, p.insertion_mm);
  }
  std::printf("%zu samples; insertion %.3f..%.3f mm; final %.3f mm %.4f rad; trajectory hash %016llx\n", traj.size(),
              lo, hi, traj.empty() ? 0.0 : traj.back().insertion_mm, traj.empty() ? 0.0 : traj.back().twist_rad,
              static_cast<unsigned long long>(trajectory_hash(traj)));
  const auto issues = check_recording(rec);
  for (const auto& i : issues) std::fprintf(stderr, "%s:%d: damaged: %s\n", pos[0].c_str(), i.line, i.what.c_str());
  if (!issues.empty()) {
    std::fprintf(stderr, "replay: %s is damaged (%zu issues): the trajectory above is not the recorded motion\n",
                 pos[0].c_str(), issues.size());
    return 3;
  }
  return 0;
}

// ---------------------------------------------------------------- calibrate
// the consumer thread keeps the latest counts and the index checks while the guide waits
struct LiveCounts {
  std::atomic<std::int64_t> insertion{0};
  std::atomic<std::int64_t> twist{0};
  std::atomic<std::uint64_t> samples{0};
  std::mutex m;
  IndexChecker index;  // under m
  IndexAxisStats twist_index() {
    std::lock_guard<std::mutex> lock(m);
    return index.twist();
  }
};

int cmd_calibrate(Args& a) {
  const bool simulated = a.flag("--simulate");
  PortSpec spec = port_spec(a);
  const double length_mm = a.num("--length-mm", 100.0);
  const int passes = static_cast<int>(a.num("--passes", 5));
  const double turns = a.num("--turns", 5.0);
  const int twist_passes = static_cast<int>(a.num("--twist-passes", 3));
  const double wheel_mm = a.num("--wheel-mm", 0.0);  // 0: the diameter the device reports
  const double sim_slip = a.num("--sim-slip", 0.005);
  const std::string out = a.str("--out", "rig-calibration.json");
  a.rest();
  if (length_mm <= 0 || passes < 1 || turns <= 0 || twist_passes < 1 || wheel_mm < 0) {
    throw std::invalid_argument("--length-mm, --passes, --turns and --twist-passes must be positive, --wheel-mm >= 0");
  }
  install_signals();

  // --simulate: an in-process simulated rig whose wheel "slips" by up to --sim-slip per pass
  std::unique_ptr<SimRig> sim;
  if (simulated) {
    sim = std::make_unique<SimRig>();
    sim->set_motion(nullptr);
    sim->start();
    spec.path = sim->port_path();
    spec.kind = PortKind::kPosix;
  }
  LinkConfig lc;
  lc.open = port_opener(spec);
  Link link(lc);
  link.start();
  LiveCounts live;
  std::atomic<bool> run{true};
  std::thread consumer([&] {
    RigTracker t;
    while (run.load()) {
      RigSample s;
      while (link.pop(s)) {
        t.apply(s);
        {
          std::lock_guard<std::mutex> lock(live.m);
          live.index.apply(s);
        }
        live.insertion.store(t.state().insertion_counts);
        live.twist.store(t.state().twist_counts);
        live.samples.fetch_add(1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  auto stop_all = [&] {
    run.store(false);
    consumer.join();
    link.stop();
    if (sim) sim->stop();
  };
  // wait for the rig
  for (int i = 0; i < 500 && live.samples.load() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (live.samples.load() == 0) {
    const LinkStats st = link.stats();
    stop_all();
    std::fprintf(stderr, "calibrate: no frames from the rig: %s\n", why_no_samples(st).c_str());
    return 1;
  }
  const LinkStats st0 = link.stats();
  wire::DeviceInfo geometry = st0.info;
  if (wheel_mm > 0) geometry.insertion_wheel_diameter_um = static_cast<std::uint32_t>(std::llround(wheel_mm * 1000.0));
  const Calibration nominal = nominal_calibration(geometry);
  {
    std::lock_guard<std::mutex> lock(live.m);
    live.index.set_counts_per_rev(st0.info.insertion_counts_per_rev, st0.info.twist_counts_per_rev);
  }
  std::printf("rig: %s firmware %s uid %08x, %u / %u counts per rev\n", st0.info.board_id, st0.info.firmware_version,
              st0.info.device_uid, st0.info.insertion_counts_per_rev, st0.info.twist_counts_per_rev);
  std::printf("calibration: %s%s\n", describe_calibration(nominal).c_str(),
              wheel_mm > 0 ? " (wheel diameter from --wheel-mm)" : "");
  if (st0.status_at_connect != 0) {
    std::printf("device reported at connect: %s\n", describe_status(st0.status_at_connect).c_str());
  }

  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> slip(0.0, sim_slip);
  auto wait_enter = [&](const std::string& prompt) {
    std::printf("%s", prompt.c_str());
    std::fflush(stdout);
    if (sim) {
      std::printf(" [simulated]\n");
      return true;
    }
    std::string line;
    return static_cast<bool>(std::getline(std::cin, line)) && !g_stop.load();
  };
  // the count once the rig has held still (samples arriving, count unchanged for 300 ms); says
  // what it is waiting for while it waits. nullopt: interrupted.
  auto hold_still = [&](const std::atomic<std::int64_t>& v) -> std::optional<std::int64_t> {
    std::printf("    hold still ...");
    std::fflush(stdout);
    StillnessDetector still;
    const std::int64_t t0 = Link::now_ns();
    std::int64_t next_hint = t0 + 3000000000;
    while (!g_stop.load()) {
      const std::int64_t now = Link::now_ns();
      const std::int64_t c = v.load();
      if (still.feed(now, c, live.samples.load())) {
        std::printf(" read %lld\n", static_cast<long long>(c));
        return c;
      }
      if (now > next_hint) {
        next_hint = now + 3000000000;
        const LinkStats st = link.stats();
        if (st.state != LinkState::kStreaming) {
          std::printf("\n    waiting for the rig: link %s (%s)", link_state_name(st.state), st.last_error.c_str());
        } else {
          std::printf("\n    waiting for the counts to stop changing (now %lld): let go of the catheter and hub",
                      static_cast<long long>(c));
        }
        std::fflush(stdout);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::nullopt;
  };

  // one axis's passes: start read still, the motion, the end read still, then judged; a
  // rejected pass is done again (up to `wanted` + 5 attempts in all)
  auto do_passes = [&](const char* axis, int wanted, const std::atomic<std::int64_t>& v, double reference,
                       double expected_counts, const std::string& start_prompt, const std::string& move_prompt,
                       const std::string& end_prompt, const std::function<void()>& sim_move,
                       const std::function<void(std::int64_t, const IndexAxisStats&)>& on_accept) {
    std::vector<CalibrationPass> kept;
    for (int attempt = 0; static_cast<int>(kept.size()) < wanted && attempt < wanted + 5; ++attempt) {
      const std::string n = std::to_string(kept.size() + 1) + "/" + std::to_string(wanted);
      if (!wait_enter("  " + std::string(axis) + " pass " + n + ": " + start_prompt + ", Enter ")) break;
      const auto c0 = hold_still(v);
      if (!c0) break;
      const IndexAxisStats before = live.twist_index();
      std::printf("    now %s\n", move_prompt.c_str());
      if (sim) sim_move();
      if (!wait_enter("    " + end_prompt + ", Enter ")) break;
      const auto c1 = hold_still(v);
      if (!c1) break;
      const std::int64_t c = *c1 - *c0;
      const PassVerdict verdict = judge_pass(c, expected_counts, kept);
      if (sim) sim->step(std::string(axis) == "insertion" ? -c : 0, std::string(axis) == "twist" ? -c : 0, 50);
      if (!verdict.accepted) {
        std::printf("    pass rejected: %s; again\n", verdict.reason.c_str());
        continue;
      }
      kept.push_back({c, reference});
      std::printf("    %lld counts (%.6f per count)\n", static_cast<long long>(c), reference / static_cast<double>(c));
      if (on_accept) on_accept(c, before);
    }
    return kept;
  };

  std::printf("\ninsertion: mark %.0f mm on the catheter. Each pass: line the first mark up with the wheel, press "
              "Enter and hold still until the count is read, push the catheter in to the second mark, press Enter "
              "and hold still again.\n",
              length_mm);
  const auto ins_passes = do_passes(
      "insertion", passes, live.insertion, length_mm, length_mm / nominal.insertion.scale,
      "line the first mark up with the wheel", "push the catheter in to the second mark", "at the second mark",
      [&] { sim->step(std::llround(length_mm / nominal.insertion.scale * (1.0 - slip(rng))), 0, 200); }, nullptr);

  std::printf("\ntwist: mark the hub. Each pass: press Enter and hold still, turn the hub %.0f full turns clockwise "
              "(seen from the user), press Enter and hold still.\n",
              turns);
  const double twist_rad = 2.0 * std::numbers::pi * turns;
  std::vector<std::string> index_warnings;
  const auto tw_passes = do_passes(
      "twist", twist_passes, live.twist, twist_rad, twist_rad / nominal.twist.scale, "the hub at its mark",
      "turn the hub " + std::to_string(static_cast<int>(turns)) + " full turns clockwise", "turned",
      [&] { sim->step(0, std::llround(twist_rad / nominal.twist.scale), 200); },
      [&](std::int64_t c, const IndexAxisStats& before) {
        // the index: one pulse per encoder revolution over the pass, each on the same grid
        const std::string why = check_index_pass(before, live.twist_index(), c, st0.info.twist_counts_per_rev);
        std::printf("    index: %s\n", why.empty() ? "one pulse per revolution, on the grid" : ("! " + why).c_str());
        if (!why.empty()) index_warnings.push_back(why);
      });
  const LinkStats st = link.stats();
  stop_all();
  const AxisFit fi = fit_axis(ins_passes, {}, nominal.insertion.scale, "mm");
  const AxisFit ft = fit_axis(tw_passes, {}, nominal.twist.scale, "rad");
  auto report = [](const char* name, const AxisFit& f, const char* unit) {
    if (!f.ok) {
      std::printf("%s: not fitted: %s\n", name, f.reasons.empty() ? "?" : f.reasons[0].c_str());
      return;
    }
    std::printf("%s: %.7f %s/count, direction %+d, repeatability %.3f %%, slip %.3f %%, residual rms %.4f %s over %d "
                "passes%s\n",
                name, f.cal.scale, unit, f.cal.direction, 100.0 * f.cal.repeatability, 100.0 * f.cal.slip,
                f.residual_rms, unit, f.cal.passes, f.bad ? "  -> BAD" : "");
    for (const auto& r : f.reasons) std::printf("  ! %s\n", r.c_str());
  };
  std::printf("\n");
  report("insertion", fi, "mm");
  report("twist", ft, "rad");
  if (st.lost + st.errors() > 0) {
    std::printf("link during calibration: %llu frames lost, %llu errors (counts are absolute: no effect on the fit)\n",
                static_cast<unsigned long long>(st.lost), static_cast<unsigned long long>(st.errors()));
  }
  if (!fi.ok || !ft.ok) {
    std::fprintf(stderr, "calibrate: nothing written\n");
    return 1;
  }
  for (const auto& w : index_warnings) std::printf("twist index: ! %s\n", w.c_str());
  Calibration cal;
  cal.insertion = fi.cal;
  cal.twist = ft.cal;
  cal.device_uid = st.info.device_uid;
  cal.note = st.info.board_id;
  cal.flagged_bad = fi.bad || ft.bad;
  save_calibration(out, cal);
  std::printf("wrote %s%s\n", out.c_str(),
              cal.flagged_bad ? " flagged bad: the tools refuse it without --force-calibration" : "");
  return fi.bad || ft.bad ? 3 : 0;
}

void usage() {
  std::printf(
      "usage: cathlab rig <tool> [options]\n\n"
      "  list\n"
      "  simulate  [--link PATH] [--rate HZ] [--script FILE | --replay REC | --still] [--loop]\n"
      "            [--drop P] [--corrupt P] [--seed N] [--protocol V] [--duration S]\n"
      "            [--wheel-mm 20] [--insertion-cpr 4096] [--twist-cpr 4096]\n"
      "  monitor   [--port P] [--calibration F [--force-calibration]] [--rate HZ] [--duration S]\n"
      "  calibrate [--port P] [--length-mm 100] [--passes 5] [--turns 5] [--twist-passes 3]\n"
      "            [--wheel-mm D (default: the device's)] [--out rig-calibration.json]\n"
      "            [--simulate [--sim-slip 0.005]]\n"
      "  record    --out FILE [--port P] [--rate HZ] [--duration S] [--frames N]\n"
      "  replay    FILE [--calibration F [--force-calibration]] [--out TRAJ]   (exit 3: damaged recording)\n"
      "  emulate   [--image qemu_netduino2.elf] [--link PATH] [--rate HZ] [--qemu PROG] [--duration S]\n\n"
      "port options: --port PATH (default: the rig's USB bridge by VID/PID), --baud B, --posix | --serial\n");
}

}  // namespace

int rig_main(int argc, char** argv) {
  if (argc < 1 || std::strcmp(argv[0], "--help") == 0 || std::strcmp(argv[0], "-h") == 0) {
    usage();
    return argc < 1 ? 2 : 0;
  }
  const std::string tool = argv[0];
  Args a(argc - 1, argv + 1);
  if (a.flag("--help")) {
    usage();
    return 0;
  }
  try {
    if (tool == "list") return a.rest(), cmd_list();
    if (tool == "simulate") return cmd_simulate(a);
    if (tool == "monitor") return cmd_monitor(a);
    if (tool == "calibrate") return cmd_calibrate(a);
    if (tool == "record") return cmd_record(a);
    if (tool == "replay") return cmd_replay(a);
    if (tool == "emulate") { int rig_emulate_main(int, char**); return rig_emulate_main(argc - 1, argv + 1); }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cathlab rig %s: %s\n", tool.c_str(), e.what());
    return 2;
  }
  std::fprintf(stderr, "cathlab rig: unknown tool '%s'\n\n", tool.c_str());
  usage();
  return 2;
}

}  // namespace cathlab::app
