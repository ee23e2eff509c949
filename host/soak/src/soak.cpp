// soak — see soak.hpp. Single-threaded driver: the rig and the link run their own threads, as in
// the app; this loop plays the app's simulation step and the trainee's hands.
//
// The check that the state "never jumps" is exact: the rig moves only by scripted steps applied
// at once (samples = 1), so every host state the loop sees must be one of the running sums of
// the steps issued so far, in order (a later sum than the last one matched). Steps are issued
// only while the link streams; before a fault the loop waits until the host has seen them all,
// so motion is never lost in an outage and the end state must equal the sum of all steps.
#include "cathlab/soak/soak.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>
#include <thread>

#include "cathlab/nav/engine.hpp"
#include "cathlab/rig/calibration.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/rig_input.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/vessel/builtin.hpp"

namespace cathlab::soak {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

rig::PortOpener sim_opener(const rig::SimRig& sim) {
  return [&sim]() -> std::unique_ptr<rig::BytePort> {
    const std::string p = sim.port_path();
    if (p.empty()) throw rig::PortError("simulated rig unplugged");
    return std::make_unique<rig::PosixPort>(p);
  };
}

rig::SimRigConfig sim_config(std::uint32_t rate_hz, std::uint64_t seed) {
  rig::SimRigConfig c;
  c.device.rate_hz = rate_hz;
  c.faults.seed = seed;
  return c;
}

rig::LinkConfig link_config(const rig::SimRig& sim, std::uint32_t rate_hz) {
  rig::LinkConfig lc;  // the app's defaults, at the rig's rate
  lc.open = sim_opener(sim);
  lc.rate_hz = rate_hz;
  return lc;
}

// the Y-tube pigtail of the nav tests (docs/nav.md): 5 F shaft, 40 deg lean, 300 deg curl
nav::CatheterDef pigtail() {
  nav::CatheterDef c;
  c.name = "pigtail_ytube";
  c.length_m = 0.1;
  nav::ShapePiece bend;
  bend.kind = nav::ShapePiece::Kind::arc;
  bend.radius_m = 20e-3;
  bend.angle_rad = 40.0 * 3.14159265358979323846 / 180.0;
  c.head.push_back(bend);
  nav::ShapePiece st;
  st.length_m = 5e-3;
  c.head.push_back(st);
  nav::ShapePiece curl;
  curl.kind = nav::ShapePiece::Kind::arc;
  curl.radius_m = 3.5e-3;
  curl.angle_rad = 300.0 * 3.14159265358979323846 / 180.0;
  c.head.push_back(curl);
  rod::Section s;
  s.outer_diameter = 1.667e-3;
  s.inner_diameter = 0.965e-3;
  s.youngs_modulus = 500e6;
  s.shear_modulus = 500e6 / 2.8;
  c.zones.push_back({"shaft", 0.0, s});
  return c;
}

nav::Settings ytube_settings() {
  nav::Settings s;
  s.wall_alpha = 1e8;
  s.head_region_m = 0.06;
  s.head_element_m = 1e-3;
  s.shaft_element_m = 2e-3;
  return s;
}

// greedy match of host states against the running sums of issued steps
class StepTruth {
 public:
  void issue(std::int64_t ins, std::int64_t tw) {
    sums_.push_back({sums_.back().first + ins, sums_.back().second + tw});
  }
  // true if (ins, tw) is a running sum at or after the last match
  bool see(std::int64_t ins, std::int64_t tw) {
    for (std::size_t k = at_; k < sums_.size(); ++k) {
      if (sums_[k].first == ins && sums_[k].second == tw) {
        at_ = k;
        return true;
      }
    }
    return false;
  }
  bool caught_up() const { return at_ + 1 == sums_.size(); }
  std::pair<std::int64_t, std::int64_t> total() const { return sums_.back(); }

 private:
  std::vector<std::pair<std::int64_t, std::int64_t>> sums_{{0, 0}};
  std::size_t at_ = 0;
};

}  // namespace

SoakResult run_app_soak(const SoakConfig& cfg) {
  SoakResult res;
  try {
    rig::SimRig sim(sim_config(cfg.rate_hz, cfg.seed));
    sim.set_motion(nullptr);
    rig::FaultConfig faults{cfg.drop_probability, cfg.corrupt_probability, cfg.seed};
    sim.set_faults(faults);
    sim.start();
    const rig::Calibration cal = rig::nominal_calibration(4096, 4096);
    rig::RigInput input(link_config(sim, cfg.rate_hz), cal);
    input.start();

    auto sc = std::make_shared<const vessel::Scene>(vessel::build_scene(vessel::y_tube_scene()));
    nav::Engine eng(sc, pigtail(), ytube_settings());
    constexpr double kStart_m = 0.04;
    eng.reset(kStart_m, 3.6);
    const double mm_per_count = cal.insertion.scale * cal.insertion.direction;
    const double rad_per_count = cal.twist.scale * cal.twist.direction;
    // keep the insertion walk within +-35 mm of the start (the Y-tube's branches are 50 mm)
    const auto limit_counts = static_cast<std::int64_t>(35.0 / std::abs(mm_per_count));
    constexpr std::int64_t kMaxStep = 150;  // counts per loop: ~2.3 mm at 60 Hz = 140 mm/s
    res.max_expected_step_counts = kMaxStep;

    std::mt19937_64 rng(cfg.seed);
    std::uniform_int_distribution<std::int64_t> step_d(-kMaxStep, kMaxStep);
    StepTruth truth;
    std::int64_t ins_total = 0, tw_total = 0, prev_ins = 0;
    enum class Phase { kRun, kQuiesce, kRecover } phase = Phase::kRun;
    int fault_kind = 0;
    Clock::time_point phase_t0 = Clock::now();
    std::vector<double> step_ms, nav_ms;
    step_ms.reserve(static_cast<std::size_t>(cfg.seconds * cfg.loop_hz) + 16);
    nav_ms.reserve(step_ms.capacity());
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg.loop_hz));
    const Clock::time_point t_start = Clock::now();
    Clock::time_point next = t_start, next_fault = t_start + std::chrono::duration_cast<Clock::duration>(
                                                                 std::chrono::duration<double>(cfg.fault_interval_s));
    double next_rss_s = 0.0;
    std::uint64_t samples_at_fault = 0;

    for (;;) {
      const double t_s = std::chrono::duration<double>(Clock::now() - t_start).count();
      if (t_s >= cfg.seconds && phase == Phase::kRun) break;
      if (t_s >= next_rss_s) {
        res.rss.push_back({t_s, rss_mb()});
        next_rss_s += cfg.rss_interval_s;
      }
      // the app's simulation step: rig state in, engine out
      const Clock::time_point t0 = Clock::now();
      const rig::RigState& st = input.update();
      const double ins_mm = static_cast<double>(st.insertion_counts) * mm_per_count;
      const double tw_rad = static_cast<double>(st.twist_counts) * rad_per_count;
      const Clock::time_point t1 = Clock::now();
      const nav::StepReport& r = eng.set_target(kStart_m + ins_mm * 1e-3, 3.6 + tw_rad);
      const double nav_dt = ms_since(t1);
      step_ms.push_back(ms_since(t0));
      nav_ms.push_back(nav_dt);
      ++res.steps;
      res.nav_not_ok += r.ok ? 0 : 1;
      res.nav_not_reached += r.reached ? 0 : 1;
      res.max_penetration_mm = std::max(res.max_penetration_mm, r.max_penetration_m * 1e3);
      res.max_jump_counts = std::max(res.max_jump_counts, std::abs(st.insertion_counts - prev_ins));
      prev_ins = st.insertion_counts;
      if (!truth.see(st.insertion_counts, st.twist_counts)) {
        res.error = "host state (" + std::to_string(st.insertion_counts) + ", " + std::to_string(st.twist_counts) +
                    ") is not a running sum of the rig's steps at t = " + std::to_string(t_s) + " s";
        break;
      }

      // the trainee's hands and the faults
      switch (phase) {
        case Phase::kRun:
          if (input.link_up() && !sim.unplugged()) {
            std::int64_t di = step_d(rng), dt = step_d(rng);
            if (ins_total + di > limit_counts || ins_total + di < -limit_counts) di = -di;
            sim.step(di, dt, 1);
            truth.issue(di, dt);
            ins_total += di;
            tw_total += dt;
          }
          if (Clock::now() >= next_fault) {
            phase = Phase::kQuiesce;
            phase_t0 = Clock::now();
          }
          break;
        case Phase::kQuiesce:
          // all issued steps seen by the host (or 3 s: then the end check fails)
          if (truth.caught_up() || ms_since(phase_t0) > 3000) {
            samples_at_fault = input.samples();
            switch (fault_kind++ % 4) {
              case 0: sim.stall(cfg.stall_ms); ++res.stalls; break;
              case 1: sim.garbage(512); break;
              case 2: sim.unplug(cfg.unplug_ms, false); break;
              default: sim.unplug(cfg.unplug_ms, true); break;
            }
            phase = Phase::kRecover;
            phase_t0 = Clock::now();
          }
          break;
        case Phase::kRecover:
          // streaming again with fresh samples (an unplug takes a moment to be noticed)
          if (ms_since(phase_t0) > std::max(cfg.stall_ms, cfg.unplug_ms) + 50 && !sim.unplugged() &&
              input.link_up() && input.samples() > samples_at_fault + 10) {
            phase = Phase::kRun;
            next_fault = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(cfg.fault_interval_s));
          } else if (ms_since(phase_t0) > 15000) {
            res.error = "link did not come back within 15 s after a fault: " + input.link().stats().last_error;
          }
          break;
      }
      if (!res.error.empty()) break;
      next += period;
      if (next < Clock::now()) next = Clock::now();  // a late step: no catch-up burst
      std::this_thread::sleep_until(next);
    }
    // let the last steps arrive, then the exact end check
    const Clock::time_point t_end = Clock::now();
    while (ms_since(t_end) < 3000) {
      const rig::RigState& st = input.update();
      if (!truth.see(st.insertion_counts, st.twist_counts) && res.error.empty())
        res.error = "host state is not a running sum of the rig's steps at the end";
      if (truth.caught_up()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    res.state_mismatch = input.state().insertion_counts - ins_total;
    if (res.error.empty() && (res.state_mismatch != 0 || input.state().twist_counts != tw_total))
      res.error = "host state differs from the rig's steps at the end by " + std::to_string(res.state_mismatch) + " counts";
    res.rss.push_back({std::chrono::duration<double>(Clock::now() - t_start).count(), rss_mb()});
    res.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    const rig::LinkStats ls = input.link().stats();
    input.stop();
    sim.stop();
    const rig::SimRigStats ss = sim.stats();
    res.device_frames = ss.frames;
    res.sent = ss.sent;
    res.dropped = ss.dropped;
    res.corrupted = ss.corrupted;
    res.unplugs = ss.unplugs;
    res.host_frames = ls.frames;
    res.lost = ls.lost;
    res.gaps = ls.gaps;
    res.link_errors = ls.errors();
    res.crc_errors = ls.crc_errors;
    res.connects = ls.connects;
    res.disconnects = ls.disconnects;
    res.queue_overflows = ls.queue_overflows;
    res.step_ms = percentiles(std::move(step_ms));
    res.nav_ms = percentiles(std::move(nav_ms));
  } catch (const std::exception& e) {
    res.error = e.what();
  }
  return res;
}

UnplugResult run_unplug_cycles(const UnplugConfig& cfg) {
  UnplugResult res;
  std::vector<double> reconnect;
  try {
    rig::SimRig sim(sim_config(cfg.rate_hz, 7));
    sim.set_motion(nullptr);
    sim.start();
    rig::RigInput input(link_config(sim, cfg.rate_hz), rig::nominal_calibration(4096, 4096));
    input.start();
    std::mt19937_64 rng(11);
    std::uniform_int_distribution<std::int64_t> d(-3000, 3000);
    std::int64_t ins = 0, tw = 0;
    auto wait = [&](const auto& pred, int timeout_ms) {
      const Clock::time_point t0 = Clock::now();
      while (!pred()) {
        input.update();
        if (ms_since(t0) > timeout_ms) return false;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      return true;
    };
    auto exact = [&] { return input.state().insertion_counts == ins && input.state().twist_counts == tw; };
    if (!wait([&] { return input.link_up() && input.samples() > 10; }, cfg.timeout_ms))
      throw std::runtime_error("link did not come up: " + input.link().stats().last_error);
    for (int c = 0; c < cfg.cycles; ++c) {
      const std::int64_t di = d(rng), dt = d(rng);
      sim.step(di, dt, 1);
      ins += di;
      tw += dt;
      if (!wait(exact, cfg.timeout_ms)) throw std::runtime_error("cycle " + std::to_string(c) + ": step not seen");
      // the unplug is noticed by its counter, not the flag: a loaded machine may not poll
      // within the short window; the reconnect time counts from the end of the outage
      const std::uint64_t unplugs0 = sim.stats().unplugs;
      const std::uint64_t connects0 = input.link().stats().connects;
      const Clock::time_point t_request = Clock::now();
      sim.unplug(cfg.unplug_ms, (c % 2) == 1);
      bool held = true;
      if (!wait([&] { held = held && exact(); return sim.stats().unplugs > unplugs0; }, cfg.timeout_ms))
        throw std::runtime_error("cycle " + std::to_string(c) + ": unplug not seen");
      // while away and until the first sample of the new connection, the state must hold exactly
      if (!wait([&] { held = held && exact(); return input.link().stats().connects > connects0; }, cfg.timeout_ms))
        throw std::runtime_error("cycle " + std::to_string(c) + ": no reconnect: " + input.link().stats().last_error);
      const std::uint64_t samples0 = input.samples();
      if (!wait([&] { held = held && exact(); return input.samples() > samples0; }, cfg.timeout_ms))
        throw std::runtime_error("cycle " + std::to_string(c) + ": no sample after the reconnect");
      reconnect.push_back(ms_since(t_request) - cfg.unplug_ms);
      held = held && exact();
      if (!held) ++res.state_jumps;
      res.max_state_error_counts = std::max(res.max_state_error_counts, std::abs(input.state().insertion_counts - ins));
      ++res.cycles;
    }
    res.connects = input.link().stats().connects;
    input.stop();
    sim.stop();
  } catch (const std::exception& e) {
    res.error = e.what();
  }
  res.reconnect_ms = percentiles(std::move(reconnect));
  return res;
}

}  // namespace cathlab::soak
