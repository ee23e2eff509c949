// cathlab soak — the soaks of host/soak: the long run of the app against the simulated rig (rig
// at 4 kHz with drops, bit flips, stalls, garbage and unplugs, the trainer's session headless:
// rig thread, physics thread, 512 px frames at 15 Hz, what `cathlab run` runs); n unplug /
// replug cycles; or (--wire) a flood of known frames through a pty and the link alone. Prints
// figures; exit 1 if a check failed (host state not the rig's, link not back, reconnect
// missing, a wrong frame accepted, a gap not counted).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "cathlab/soak/app_soak.hpp"
#include "cathlab/soak/wire_soak.hpp"
#include "command.hpp"

namespace cathlab::app {

namespace {

void usage() {
  std::printf(
      "usage: cathlab soak [--seconds 60] [--rate 4000] [--drop 0.001] [--corrupt 0.005]\n"
      "                    [--fault-interval 5] [--rss-interval 10] [--seed N]\n"
      "                    [--scene builtin:aortic_arch_I] [--catheter berenstein] [--size 512]\n"
      "       cathlab soak --unplug-cycles 100 [--unplug-ms 50]\n"
      "       cathlab soak --wire [--frames 1e6] [--drop 0.001] [--corrupt 0.01] [--seed N] [--timeout 3600]\n"
      "  the simulated rig at --rate with faults (a stall, garbage or an unplug every\n"
      "  --fault-interval s) driving the trainer's session headless (cathlab run's code, no files):\n"
      "  frames, gaps, errors, RSS over time, step-time p50/p99/max, exact host state; or\n"
      "  unplug/replug cycles with reconnect times; or (--wire) known frames as fast as a pty takes\n"
      "  them through the link, each checked: none wrong, every gap counted\n");
}

void print_p(const char* what, const soak::Percentiles& p) {
  std::printf("%-22s p50 %8.3f  p99 %8.3f  max %8.3f ms  (n %lld)\n", what, p.p50, p.p99, p.max,
              static_cast<long long>(p.n));
}

int print_wire(const soak::WireSoakConfig& c, const soak::WireSoakResult& r) {
  if (!r.completed) {
    std::fprintf(stderr, "soak: %s\n", r.error.c_str());
    return 1;
  }
  std::printf("soak: %llu frames in %.2f s (%.0f frames/s, %.1f MB)\n", static_cast<unsigned long long>(c.frames),
              r.seconds, static_cast<double>(c.frames) / r.seconds, static_cast<double>(r.bytes) * 1e-6);
  std::printf("  injected   %llu dropped, %llu corrupted\n", static_cast<unsigned long long>(r.dropped),
              static_cast<unsigned long long>(r.corrupted));
  std::printf("  accepted   %llu, wrong %llu, corrupted-but-accepted %llu\n", static_cast<unsigned long long>(r.accepted),
              static_cast<unsigned long long>(r.wrong), static_cast<unsigned long long>(r.corrupted_accepted));
  std::printf("  missing    %llu in %llu runs (%llu intact frames taken by a neighbour's corruption)\n",
              static_cast<unsigned long long>(r.missing), static_cast<unsigned long long>(r.missing_runs),
              static_cast<unsigned long long>(r.collateral));
  std::printf("  link       lost %llu in %llu gaps, %llu errors (%llu crc), %llu queue overflows -> gaps %s\n",
              static_cast<unsigned long long>(r.link_lost), static_cast<unsigned long long>(r.link_gaps),
              static_cast<unsigned long long>(r.link_errors), static_cast<unsigned long long>(r.link_crc),
              static_cast<unsigned long long>(r.queue_overflows), r.gaps_exact() ? "exact" : "MISMATCH");
  return r.wrong == 0 && r.gaps_exact() ? 0 : 1;
}

}  // namespace

int soak_main(int argc, char** argv) {
  soak::AppSoakConfig c;
  soak::UnplugConfig u;
  soak::WireSoakConfig w;
  bool unplug = false;
  bool wire = false;
  for (int i = 0; i < argc; ++i) wire = wire || std::strcmp(argv[i], "--wire") == 0;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    auto val = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    auto num = [&](double lo, double hi) {
      const char* s = val();
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (end == s || *end != '\0' || !(v >= lo && v <= hi)) {
        std::fprintf(stderr, "soak: %s: '%s' is not a number in [%g, %g]\n", a.c_str(), s, lo, hi);
        std::exit(2);
      }
      return v;
    };
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--wire") {
      // picked above: --drop, --corrupt and --seed below go to the wire soak
    } else if (wire && a == "--frames") w.frames = static_cast<std::uint64_t>(num(2, 4294967280.0));
    else if (wire && a == "--timeout") w.timeout_s = static_cast<int>(num(1, 7 * 86400));
    else if (wire && a == "--drop") w.drop_probability = num(0, 0.5);
    else if (wire && a == "--corrupt") w.corrupt_probability = num(0, 0.5);
    else if (wire && a == "--seed") w.seed = static_cast<std::uint64_t>(num(0, 9e15));
    else if (a == "--seconds") c.seconds = num(1, 7 * 86400);
    else if (a == "--rate") u.rate_hz = c.rate_hz = static_cast<std::uint32_t>(num(10, 4000));
    else if (a == "--drop") c.drop_probability = num(0, 0.5);
    else if (a == "--corrupt") c.corrupt_probability = num(0, 0.5);
    else if (a == "--fault-interval") c.fault_interval_s = num(0.5, 3600);
    else if (a == "--rss-interval") c.rss_interval_s = num(0.1, 3600);
    else if (a == "--seed") c.seed = static_cast<std::uint64_t>(num(0, 9e15));
    else if (a == "--scene") c.scene = val();
    else if (a == "--catheter") c.catheter = val();
    else if (a == "--size") c.image_px = static_cast<int>(num(16, 4096));
    else if (a == "--unplug-cycles") { unplug = true; u.cycles = static_cast<int>(num(1, 1e6)); }
    else if (a == "--unplug-ms") u.unplug_ms = static_cast<int>(num(1, 60000));
    else {
      std::fprintf(stderr, "soak: unknown argument %s\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (wire) return print_wire(w, soak::run_wire_soak(w));
  if (unplug) {
    const soak::UnplugResult r = soak::run_unplug_cycles(u);
    std::printf("unplug/replug: %d cycles (%d ms away, alternate power cycles), %llu connects\n", r.cycles,
                u.unplug_ms, static_cast<unsigned long long>(r.connects));
    print_p("reconnect (replug->sample)", r.reconnect_ms);
    std::printf("state jumps: %d cycles, max error %lld counts\n", r.state_jumps,
                static_cast<long long>(r.max_state_error_counts));
    if (!r.error.empty()) std::fprintf(stderr, "soak: %s\n", r.error.c_str());
    return (r.error.empty() && r.state_jumps == 0 && r.cycles == u.cycles) ? 0 : 1;
  }
  const soak::AppSoakResult r = soak::run_app_soak(c);
  std::printf("soak: %.1f s at %u Hz through the session (%s, %s, %d px at %.0f Hz)\n", r.seconds, c.rate_hz,
              c.scene.c_str(), c.catheter.c_str(), c.image_px, c.frame_hz);
  std::printf("device: %llu frames, %llu sent, %llu dropped, %llu corrupted, %llu unplugs, %llu stalls\n",
              (unsigned long long)r.device_frames, (unsigned long long)r.sent, (unsigned long long)r.dropped,
              (unsigned long long)r.corrupted, (unsigned long long)r.unplugs, (unsigned long long)r.stalls);
  std::printf("host:   %llu frames, %llu lost in %llu gaps, %llu errors (%llu crc), %llu connects, %llu disconnects, "
              "%llu queue overflows\n",
              (unsigned long long)r.host_frames, (unsigned long long)r.lost, (unsigned long long)r.gaps,
              (unsigned long long)r.link_errors, (unsigned long long)r.crc_errors, (unsigned long long)r.connects,
              (unsigned long long)r.disconnects, (unsigned long long)r.queue_overflows);
  std::printf("session: %llu frames (longest gap %.0f ms, %llu with contrast), %llu engine steps (%llu not reached), "
              "%llu rig updates\n",
              (unsigned long long)r.frames, r.frame_gap_max_ms, (unsigned long long)r.inject_frames,
              (unsigned long long)r.steps, (unsigned long long)r.nav_not_reached, (unsigned long long)r.rig_updates);
  std::printf("         fluoro %.1f s, contrast %.1f mL, max penetration %.4f mm\n", r.fluoro_s, r.contrast_ml,
              r.max_penetration_mm);
  print_p("engine step", r.step_ms);
  print_p("image", r.render_ms);
  print_p("rig->pixels", r.rig_to_pixels_ms);
  print_p("pedal->frame", r.pedal_ms);
  std::printf("state: max change per rig update %lld counts (largest scripted step %lld), end mismatch %lld, "
              "last engine target %s the end state\n",
              (long long)r.max_jump_counts, (long long)r.max_expected_step_counts, (long long)r.state_mismatch,
              r.target_matches_state ? "==" : "!=");
  std::printf("session log in memory: %.1f MB\n", r.log_mb);
  std::printf("rss [MB]:");
  for (const auto& s : r.rss) std::printf(" %.0fs=%.1f", s.t_s, s.rss_mb);
  std::printf("\n");
  if (!r.error.empty()) {
    std::fprintf(stderr, "soak: %s\n", r.error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace cathlab::app
