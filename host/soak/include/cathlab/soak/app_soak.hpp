// soak — the app run for a long time against the simulated rig, with faults.
//
// run_app_soak: the real session (cathlab_session's run_live: rig thread, physics thread, frame
// loop, the same code `cathlab run` runs) headless, no files, 512 x 512 frames at 15 Hz, on the
// trainee's default scene and catheter (aortic arch, femoral access, Berenstein). The rig is a
// SimRig at rate_hz (4 kHz: the firmware's highest rate) with random frame drops and bit flips,
// and every few seconds a stall, a burst of line garbage and an unplug (alternately with and
// without a power cycle); the fluoro pedal is held and the contrast pedal pressed for 1 s every
// 10 s. The rig moves by scripted steps (known totals), so the host state can be checked
// exactly: every state the session's rig thread applied must be a running sum of the steps the
// device counted while plugged (motion while unplugged is not seen by design, docs/rig.md), the
// end state must be their total, and the engine's last target must be that state.
//
// run_unplug_cycles: n cycles of unplug -> replug (alternating power cycle); per cycle the time
// from the replug to the first fresh sample on the host, and the state check across it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cathlab/stats/percentiles.hpp"

namespace cathlab::soak {

struct AppSoakConfig {
  double seconds = 60.0;
  std::uint32_t rate_hz = 4000;
  double loop_hz = 60.0;             // the trainee's hands: rig steps issued per second
  std::string scene = "builtin:aortic_arch_I";
  std::string catheter = "berenstein";
  int image_px = 512;
  double frame_hz = 15.0;
  double drop_probability = 1e-3;
  double corrupt_probability = 5e-3;
  double fault_interval_s = 5.0;     // a stall, garbage, or an unplug every this long
  int stall_ms = 250;
  int unplug_ms = 300;
  std::uint64_t seed = 20261213;
  double rss_interval_s = 10.0;      // RSS sample spacing
};

using stats::Percentiles;

struct RssSample {
  double t_s;
  double rss_mb;
};

struct AppSoakResult {
  std::string error;                 // non-empty: the run could not start or a check failed
  double seconds = 0;
  std::uint64_t device_frames = 0, sent = 0, dropped = 0, corrupted = 0, unplugs = 0, stalls = 0;
  std::uint64_t host_frames = 0, lost = 0, gaps = 0, link_errors = 0, crc_errors = 0, connects = 0,
                disconnects = 0, queue_overflows = 0;
  std::uint64_t frames = 0;          // session frames formed
  std::uint64_t inject_frames = 0;   // frames with the contrast pedal down
  std::uint64_t rig_updates = 0;     // batches of samples the session's rig thread applied
  std::uint64_t steps = 0, nav_not_reached = 0;
  double max_penetration_mm = 0;
  double contrast_ml = 0, fluoro_s = 0;
  Percentiles step_ms;               // engine step (Engine::set_target) in the session
  Percentiles render_ms;             // image formation per frame
  Percentiles rig_to_pixels_ms;      // rig sample -> frame showing its motion
  Percentiles pedal_ms;              // pedal change -> frame using it
  std::int64_t pedal_frames_late_max = 0;
  double frame_gap_max_ms = 0;       // longest wall time between two frames
  std::vector<RssSample> rss;        // RSS over time, the last one just before the session ends
  std::int64_t max_jump_counts = 0;  // largest change of the host insertion state in one rig update
                                     // (two steps when the rig thread took two at once)
  std::int64_t max_expected_step_counts = 0;  // the largest scripted step
  std::int64_t state_mismatch = 0;   // host state minus the counted truth at the end (must be 0)
  bool target_matches_state = false; // the last engine target is the end state (exactly)
  double log_mb = 0;                 // the in-memory session log at the end (grows by design)
};

AppSoakResult run_app_soak(const AppSoakConfig& cfg);

struct UnplugConfig {
  int cycles = 100;
  int unplug_ms = 50;
  std::uint32_t rate_hz = 4000;
  int timeout_ms = 10000;            // per reconnect
};

struct UnplugResult {
  std::string error;
  int cycles = 0;
  Percentiles reconnect_ms;          // replug -> first fresh sample on the host
  int state_jumps = 0;               // cycles after which the host state was not exactly the truth
  std::int64_t max_state_error_counts = 0;
  std::uint64_t connects = 0;
};

UnplugResult run_unplug_cycles(const UnplugConfig& cfg);

double rss_mb();  // this process's resident set [MB] (/proc/self/status VmRSS)

}  // namespace cathlab::soak
