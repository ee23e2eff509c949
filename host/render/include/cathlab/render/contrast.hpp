// contrast — transport of an injected contrast bolus through the vessel tree.
//
// The tree is a directed graph over all centreline samples: consecutive samples are joined in
// the vessel's flow direction, and each branch is joined to the nearest sample of its parent at
// the branch end that touches the parent (parent -> branch if the branch carries flow away from
// it). At injection start the transit time tau_i from the tip to every reachable sample is found
// by Dijkstra with edge cost length / blood velocity; samples upstream of the tip or in other
// branches are unreachable and never see contrast.
//
// A bolus injected at rate Q for duration D mixes with the blood flow at the tip,
// c_mix = Q / (Q + q) with q the vessel's mean flow (Vessel::mean_flow_m3_s) or, where the
// anatomy does not give one, q = k u pi r^2 with k the mean-to-peak flow ratio (u is the peak
// velocity of §5.1), and reaches sample i as a rectangular pulse delayed by tau_i,
// smoothed by a first-order lag of time constant T_w (dispersion and washout):
//
//   c_i(t) = c_mix (1 - exp(-s/T_w))                       0 <= s <= D,   s = t - t0 - tau_i
//   c_i(t) = c_mix (1 - exp(-D/T_w)) exp(-(s - D)/T_w)     s > D
//
// Defaults (REFERENCES.md §5.2, §5.3): a neuro hand/power bolus into a CCA of 7.2 mL/s and
// 9.9 mL (Yousem & Trinh 2001, row "Neuro survey ... CCA"), so D = 1.4 s; the lag T_w = 0.5 s
// is our choice so that a vessel clears within ~2 s after the tail passes, in line with the §5.3
// modelling note (opacity lasts about the injection, then washes out over the local transit
// time). Blood velocities per vessel come from the Anatomy (§5.1 rows).
#pragma once

#include <limits>
#include <vector>

#include "cathlab/render/anatomy.hpp"

namespace cathlab::render {

struct ContrastParams {
  double injection_rate_m3_s = 7.2e-6;   // 7.2 mL/s (§5.2 Yousem & Trinh 2001, CCA)
  double bolus_volume_m3 = 9.9e-6;       // 9.9 mL per press (§5.2, same row)
  double washout_time_constant_s = 0.5;  // T_w, model choice (§5.3 note)
  double max_mix_fraction = 0.9;         // c_mix cap: some blood always mixes in
  // mean volume flow / (peak velocity x lumen area): 0.28 from §5.1, CCA volume flow 415 mL/min
  // (PMID 9356614) over PSV 0.63 m/s (Charles Univ. rows) in a 3.5 mm radius lumen (D)
  double mean_to_peak_flow = 0.28;
  // reflux: a fast bolus also runs upstream of the tip, by L = reflux_at_onset + slope (Q - onset)
  // for Q >= onset (capped at max_reflux), and from there down every branch it passes. Bench
  // test of 4-5 F flush catheters, 10 / 15 / 20 mL/s: upstream reflux 1.5-7 cm (REFERENCES 5.2,
  // Froelich et al. 1992); the line through both ends of that range. Below 10 mL/s (selective
  // runs) no reflux: the row has no data there
  double reflux_onset_m3_s = 10e-6;
  double reflux_at_onset_m = 0.015;
  double reflux_slope_m_per_m3_s = 5.5e3;  // (0.07 - 0.015) m / (10 mL/s)
  double max_reflux_m = 0.1;
};

// upstream reflux length [m] of a bolus at rate q (ContrastParams: 0 below the onset)
double reflux_length_m(const ContrastParams& p, double q_m3_s);

void validate(const ContrastParams& p);

class ContrastTransport {
 public:
  ContrastTransport(const Anatomy& anatomy, const ContrastParams& params);

  // starts a bolus at time t from a point in the lumen; returns false (nothing injected) if the
  // point is in no vessel. The bolus ends by itself once bolus_volume is delivered.
  bool start_injection(double t_s, const Eigen::Vector3d& tip_W);
  // ends the running bolus early (key released)
  void stop_injection(double t_s);
  bool injecting(double t_s) const;

  // concentration (fraction of contrast medium in blood) of every sample at time t
  void update(double t_s);
  double concentration(int vessel, int sample) const { return conc_[offset_[vessel] + sample]; }
  double concentration_at(int graph_index) const { return conc_[graph_index]; }
  // largest concentration of any sample at the last update
  double max_concentration() const { return max_conc_; }

  // contrast volume delivered up to time t [m^3]
  double volume_used_m3(double t_s) const;
  // transit time [s] from the last injection site to a sample (infinity if not downstream)
  double transit_time(int vessel, int sample) const;

  int sample_count() const { return static_cast<int>(conc_.size()); }
  int sample_index(int vessel, int sample) const { return offset_[vessel] + sample; }

 private:
  struct Edge {
    int to;
    double dt_s;
    double len_m;
  };
  struct Pulse {
    std::vector<double> tau_s;  // transit time per sample (infinity: unreachable)
    double t0_s, t1_s;          // injection start and end
    double c_mix;
    double tau_max_s;           // largest finite transit time
  };

  const Anatomy& anatomy_;
  ContrastParams params_;
  std::vector<int> offset_;               // first graph node of each vessel
  std::vector<std::vector<Edge>> edges_;  // out-edges per node
  std::vector<std::vector<Edge>> upstream_;  // the same edges reversed (reflux)
  std::vector<double> reflux_dist_;          // scratch: distance against the flow from the tip
  std::vector<Pulse> pulses_;
  std::vector<double> conc_;
  double max_conc_ = 0.0;
  double volume_before_m3_ = 0.0;  // delivered by pulses already dropped
};

}  // namespace cathlab::render
