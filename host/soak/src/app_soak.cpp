// app soak — see app_soak.hpp. The session runs on this thread (run_live returns when the driver says
// so); a driver thread plays the trainee's hands and the faults, as the app's user would, and
// the session's rig-thread hook checks every host state it applied against the truth.
//
// The check that the state "never jumps" is exact: the rig moves only by scripted steps applied
// at once (samples = 1), so every host state the session sees must be one of the running sums of
// the steps issued so far, in order (a later sum than the last one matched). Steps are issued
// only while the link streams; before a fault the driver waits until the host has seen them all,
// so motion is never lost in an outage and the end state must equal the sum of all steps.
#include "cathlab/soak/app_soak.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "cathlab/nav/engine.hpp"
#include "cathlab/rig/calibration.hpp"
#include "cathlab/rig/port.hpp"
#include "cathlab/rig/rig_input.hpp"
#include "cathlab/rig/sim_rig.hpp"
#include "cathlab/session/session.hpp"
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

AppSoakResult run_app_soak(const AppSoakConfig& cfg) {
  AppSoakResult res;
  try {
    rig::SimRig sim(sim_config(cfg.rate_hz, cfg.seed));
    sim.set_motion(nullptr);
    rig::FaultConfig faults{cfg.drop_probability, cfg.corrupt_probability, cfg.seed};
    sim.set_faults(faults);
    sim.start();
    const rig::Calibration cal = rig::nominal_calibration(rig::device_info(sim_config(cfg.rate_hz, cfg.seed).device));
    rig::Link link(link_config(sim, cfg.rate_hz));
    const double mm_per_count = cal.insertion.scale * cal.insertion.direction;
    // the insertion walk stays within -10 .. +60 mm of the sheath start (the femoral access and
    // the iliac): reversing, large steps, but never out of the sheath
    const auto lo_counts = static_cast<std::int64_t>(-10.0 / std::abs(mm_per_count));
    const auto hi_counts = static_cast<std::int64_t>(60.0 / std::abs(mm_per_count));
    constexpr std::int64_t kMaxStep = 150;  // counts per step: ~2.3 mm at 60 Hz = 140 mm/s
    res.max_expected_step_counts = kMaxStep;

    // the session's rig thread reports every state it applied
    std::mutex truth_mutex;
    StepTruth truth;
    std::string truth_error;
    rig::RigState last_state;
    std::int64_t prev_ins = 0, max_jump = 0;
    std::uint64_t rig_updates = 0;
    const Clock::time_point t_start = Clock::now();

    session::SessionConfig sc;
    sc.scene = cfg.scene;
    sc.catheters = {cfg.catheter};
    sc.width = sc.height = cfg.image_px;
    sc.frame_hz = cfg.frame_hz;
    sc.png_every = 0;
    sc.out_dir = "";
    sc.frames = 0;  // until the driver quits
    sc.on_rig = [&](const rig::RigState& st) {
      std::lock_guard<std::mutex> lk(truth_mutex);
      ++rig_updates;
      max_jump = std::max(max_jump, std::abs(st.insertion_counts - prev_ins));
      prev_ins = st.insertion_counts;
      last_state = st;
      if (truth_error.empty() && !truth.see(st.insertion_counts, st.twist_counts))
        truth_error = "host state (" + std::to_string(st.insertion_counts) + ", " + std::to_string(st.twist_counts) +
                      ") is not a running sum of the rig's steps at t = " +
                      std::to_string(std::chrono::duration<double>(Clock::now() - t_start).count()) + " s";
    };
    // the engine target the session forms from a rig state (no reset, no keyboard offset)
    auto target_of = [](const rig::RigState& st) {
      return std::pair<double, double>{nav::Settings{}.initial_inserted_m + (st.insertion.value * 1e-3 - 0.0) + 0.0,
                                       st.twist.value - 0.0};
    };
    std::pair<double, double> last_target{std::nan(""), std::nan("")};
    sc.before_step = [&](const session::StepRecord& r) {
      std::lock_guard<std::mutex> lk(truth_mutex);
      last_target = {r.target_inserted_m, r.target_twist_rad};
    };
    auto solving_last = [&] {
      std::lock_guard<std::mutex> lk(truth_mutex);
      return truth.caught_up() && last_target == target_of(last_state);
    };
    auto caught_up = [&] {
      std::lock_guard<std::mutex> lk(truth_mutex);
      return truth.caught_up();
    };
    auto samples = [&] {
      std::lock_guard<std::mutex> lk(truth_mutex);
      return rig_updates;
    };

    // the driver: the trainee's hands (steps, pedals) and the faults
    std::atomic<bool> done{false};
    std::string driver_error;
    std::int64_t ins_total = 0, tw_total = 0;
    std::thread driver([&] {
      std::mt19937_64 rng(cfg.seed);
      std::uniform_int_distribution<std::int64_t> step_d(-kMaxStep, kMaxStep);
      enum class Phase { kRun, kQuiesce, kRecover } phase = Phase::kRun;
      int fault_kind = 0;
      Clock::time_point phase_t0 = Clock::now();
      const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / cfg.loop_hz));
      const auto secs = [](double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); };
      Clock::time_point next = Clock::now(), next_fault = t_start + secs(cfg.fault_interval_s);
      double next_rss_s = 0.0;
      std::uint64_t updates_at_fault = 0, updates_at_down = 0;
      auto streaming = [&] { return link.state() == rig::LinkState::kStreaming; };
      for (;;) {
        const double t_s = std::chrono::duration<double>(Clock::now() - t_start).count();
        if (t_s >= cfg.seconds && phase == Phase::kRun) break;
        if (t_s >= next_rss_s) {
          res.rss.push_back({t_s, rss_mb()});
          next_rss_s += cfg.rss_interval_s;
        }
        // fluoro held throughout; contrast for 1 s in every 10
        const bool contrast = std::fmod(t_s, 10.0) >= 5.0 && std::fmod(t_s, 10.0) < 6.0;
        const auto fluoro_bit = static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_FLUORO);
        const auto contrast_bit = static_cast<std::uint32_t>(cathlab_rig_InputBit_INPUT_PEDAL_CONTRAST);
        sim.set_inputs(fluoro_bit | (contrast ? contrast_bit : 0u));
        switch (phase) {
          case Phase::kRun:
            // a step only once the session's tracker has taken a sample of this connection: the
            // first sample of a connection only sets the reference (a step before it is absorbed)
            if (!streaming() || sim.unplugged()) updates_at_down = samples();
            if (streaming() && !sim.unplugged() && samples() > updates_at_down + 2) {
              std::int64_t di = step_d(rng), dt = step_d(rng);
              if (ins_total + di > hi_counts || ins_total + di < lo_counts) di = -di;
              {
                std::lock_guard<std::mutex> lk(truth_mutex);
                truth.issue(di, dt);  // before the rig can move: the hook must know the sum
              }
              sim.step(di, dt, 1);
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
            if (caught_up() || ms_since(phase_t0) > 3000) {
              updates_at_fault = samples();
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
            if (ms_since(phase_t0) > std::max(cfg.stall_ms, cfg.unplug_ms) + 50 && !sim.unplugged() && streaming() &&
                samples() > updates_at_fault + 10) {
              phase = Phase::kRun;
              next_fault = Clock::now() + secs(cfg.fault_interval_s);
            } else if (ms_since(phase_t0) > 15000) {
              driver_error = "link did not come back within 15 s after a fault: " + link.stats().last_error;
            }
            break;
        }
        if (!driver_error.empty()) break;
        {
          std::lock_guard<std::mutex> lk(truth_mutex);
          if (!truth_error.empty()) break;
        }
        next += period;
        if (next < Clock::now()) next = Clock::now();  // a late step: no catch-up burst
        std::this_thread::sleep_until(next);
      }
      // let the last steps arrive and the solver start on the last target (the session ends after
      // the step in progress), then end the session
      const Clock::time_point t_end = Clock::now();
      while (!solving_last() && ms_since(t_end) < 20000) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      // the last RSS sample while the session still holds everything (after it, its memory is freed)
      res.rss.push_back({std::chrono::duration<double>(Clock::now() - t_start).count(), rss_mb()});
      done.store(true);
    });

    struct Quit final : session::FrontEnd {
      std::atomic<bool>* done;
      explicit Quit(std::atomic<bool>* d) : done(d) {}
      void show(const render::Image&) override {}
      std::vector<session::UserInput> poll() override {
        if (done->load()) return {{session::Command::kQuit, true}};
        return {};
      }
    } fe(&done);
    session::SessionResult sr;
    try {
      sr = session::run_live(sc, link, cal, &fe);
    } catch (...) {
      done.store(true);
      driver.join();
      throw;
    }
    driver.join();
    res.error = driver_error;
    {
      std::lock_guard<std::mutex> lk(truth_mutex);
      if (res.error.empty()) res.error = truth_error;
      res.state_mismatch = last_state.insertion_counts - ins_total;
      if (res.error.empty() && (res.state_mismatch != 0 || last_state.twist_counts != tw_total))
        res.error = "host state differs from the rig's steps at the end by " + std::to_string(res.state_mismatch) +
                    " counts";
      res.max_jump_counts = max_jump;
      res.rig_updates = rig_updates;
      // the engine solved for the end state: the session's target formula (no reset, no keys)
      if (!sr.log.steps.empty()) {
        const auto& s = sr.log.steps.back();
        res.target_matches_state = std::pair<double, double>{s.target_inserted_m, s.target_twist_rad} == target_of(last_state);
      }
    }
    res.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
    sim.stop();
    const auto& m = sr.metrics;
    const rig::LinkStats& ls = m.link;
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
    res.frames = static_cast<std::uint64_t>(m.frames);
    for (const auto& f : sr.log.frames) res.inject_frames += f.inject ? 1 : 0;
    for (std::size_t i = 1; i < sr.log.frames.size(); ++i)
      res.frame_gap_max_ms = std::max(res.frame_gap_max_ms, (sr.log.frames[i].t_s - sr.log.frames[i - 1].t_s) * 1e3);
    res.steps = static_cast<std::uint64_t>(m.steps);
    res.nav_not_reached = static_cast<std::uint64_t>(m.steps_not_reached);
    res.max_penetration_mm = m.max_penetration_mm;
    res.contrast_ml = m.contrast_used_ml;
    res.fluoro_s = m.fluoro_time_s;
    res.step_ms = m.step_ms;
    res.render_ms = m.render_ms;
    res.rig_to_pixels_ms = m.latency_ms;
    res.pedal_ms = m.pedal_ms;
    res.pedal_frames_late_max = m.pedal_frames_max;
    res.log_mb = (static_cast<double>(sr.log.steps.capacity() * sizeof(session::StepRecord) +
                                      sr.log.frames.capacity() * sizeof(session::FrameRecord)) +
                  8.0 * static_cast<double>(m.steps + 3 * m.frames)) / 1048576.0;  // + the timing tallies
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
    rig::RigInput input(link_config(sim, cfg.rate_hz), rig::nominal_until_connected());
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
  res.reconnect_ms = stats::percentiles(std::move(reconnect));
  return res;
}

}  // namespace cathlab::soak
