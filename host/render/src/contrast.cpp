// contrast — flow graph, Dijkstra transit times, lagged rectangular pulses (see header).
#include "cathlab/render/contrast.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <stdexcept>
#include <string>

namespace cathlab::render {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// a pulse whose every sample has decayed below this fraction of c_mix is dropped
constexpr double kNegligible = 1e-4;
}  // namespace

void validate(const ContrastParams& p) {
  auto bad = [](const char* f) { throw std::invalid_argument(std::string("contrast.") + f + ": must be positive and finite"); };
  if (!(p.injection_rate_m3_s > 0.0) || !std::isfinite(p.injection_rate_m3_s)) bad("injection_rate_m3_s");
  if (!(p.bolus_volume_m3 > 0.0) || !std::isfinite(p.bolus_volume_m3)) bad("bolus_volume_m3");
  if (!(p.washout_time_constant_s > 0.0) || !std::isfinite(p.washout_time_constant_s)) bad("washout_time_constant_s");
  if (!(p.max_mix_fraction > 0.0) || !(p.max_mix_fraction <= 1.0)) bad("max_mix_fraction");
  if (!(p.mean_to_peak_flow > 0.0) || !std::isfinite(p.mean_to_peak_flow)) bad("mean_to_peak_flow");
  auto nonneg = [](double v, const char* f) {
    if (!(v >= 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("contrast.") + f + ": must be >= 0 and finite");
  };
  nonneg(p.reflux_onset_m3_s, "reflux_onset_m3_s");
  nonneg(p.reflux_at_onset_m, "reflux_at_onset_m");
  nonneg(p.reflux_slope_m_per_m3_s, "reflux_slope_m_per_m3_s");
  nonneg(p.max_reflux_m, "max_reflux_m");
}

double reflux_length_m(const ContrastParams& p, double q) {
  if (!(q >= p.reflux_onset_m3_s)) return 0.0;
  return std::min(p.max_reflux_m, p.reflux_at_onset_m + p.reflux_slope_m_per_m3_s * (q - p.reflux_onset_m3_s));
}

ContrastTransport::ContrastTransport(const Anatomy& anatomy, const ContrastParams& params)
    : anatomy_(anatomy), params_(params) {
  validate(anatomy);
  validate(params);
  const int nv = static_cast<int>(anatomy.vessels.size());
  int total = 0;
  for (const Vessel& v : anatomy.vessels) {
    offset_.push_back(total);
    total += static_cast<int>(v.centreline_m.size());
  }
  edges_.resize(total);
  conc_.assign(total, 0.0);
  for (int v = 0; v < nv; ++v) {
    const Vessel& vs = anatomy.vessels[v];
    const int n = static_cast<int>(vs.centreline_m.size());
    for (int i = 0; i + 1 < n; ++i) {
      const double len = (vs.centreline_m[i + 1] - vs.centreline_m[i]).norm();
      const double dt = len / vs.blood_velocity_m_s;
      if (vs.flow_toward_end) edges_[offset_[v] + i].push_back({offset_[v] + i + 1, dt, len});
      else edges_[offset_[v] + i + 1].push_back({offset_[v] + i, dt, len});
    }
    if (vs.parent < 0) continue;
    // junction: the branch end nearer to the parent's centreline, joined to its nearest sample
    const Vessel& pv = anatomy.vessels[vs.parent];
    auto nearest = [&](const Eigen::Vector3d& p, double& dist) {
      int best = 0;
      dist = kInf;
      for (int k = 0; k < static_cast<int>(pv.centreline_m.size()); ++k) {
        const double dd = (pv.centreline_m[k] - p).norm();
        if (dd < dist) {
          dist = dd;
          best = k;
        }
      }
      return best;
    };
    double d_first = 0.0, d_last = 0.0;
    const int k_first = nearest(vs.centreline_m.front(), d_first);
    const int k_last = nearest(vs.centreline_m.back(), d_last);
    const bool at_start = d_first <= d_last;
    const int own = offset_[v] + (at_start ? 0 : n - 1);
    const int par = offset_[vs.parent] + (at_start ? k_first : k_last);
    const double len = at_start ? d_first : d_last;
    const double dt = len / vs.blood_velocity_m_s;
    // flow leaves the parent into the branch if the branch runs away from the junction
    if (vs.flow_toward_end == at_start) edges_[par].push_back({own, dt, len});
    else edges_[own].push_back({par, dt, len});
  }
  upstream_.resize(total);
  for (int from = 0; from < total; ++from)
    for (const Edge& e : edges_[from]) upstream_[e.to].push_back({from, e.dt_s, e.len_m});
}

bool ContrastTransport::start_injection(double t, const Eigen::Vector3d& tip) {
  const VesselLocation loc = locate(anatomy_, tip);
  if (loc.vessel < 0) return false;
  stop_injection(t);
  const Vessel& vs = anatomy_.vessels[loc.vessel];
  const double seg_len = (vs.centreline_m[loc.segment + 1] - vs.centreline_m[loc.segment]).norm();
  // the first sample downstream of the tip and the time to reach it
  const int first = offset_[loc.vessel] + loc.segment + (vs.flow_toward_end ? 1 : 0);
  const double t_first = (vs.flow_toward_end ? 1.0 - loc.fraction : loc.fraction) * seg_len / vs.blood_velocity_m_s;
  Pulse p;
  p.tau_s.assign(conc_.size(), kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  p.tau_s[first] = t_first;
  open.push({t_first, first});
  // reflux: the samples within L upstream of the tip (against the flow edges), reached at the
  // blood's speed, seed the downstream search too, so branches leaving there fill
  if (const double reach = reflux_length_m(params_, params_.injection_rate_m3_s); reach > 0.0) {
    const int up = offset_[loc.vessel] + loc.segment + (vs.flow_toward_end ? 0 : 1);
    const double d_up = (vs.flow_toward_end ? loc.fraction : 1.0 - loc.fraction) * seg_len;
    const double t_up = d_up / vs.blood_velocity_m_s;
    // (distance, node) best-first against the flow; reflux_tau_ holds each node's arrival time
    std::vector<double>& dist = reflux_dist_;
    dist.assign(conc_.size(), kInf);
    std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>> back;
    if (d_up <= reach) {
      dist[up] = d_up;
      back.push({d_up, up});
      if (t_up < p.tau_s[up]) {
        p.tau_s[up] = t_up;
        open.push({t_up, up});
      }
    }
    while (!back.empty()) {
      const auto [dd, node] = back.top();
      back.pop();
      if (dd > dist[node]) continue;
      const double tn = p.tau_s[node];
      for (const Edge& e : upstream_[node]) {
        const double nd = dd + e.len_m;
        if (nd > reach || !(nd < dist[e.to])) continue;
        dist[e.to] = nd;
        back.push({nd, e.to});
        if (tn + e.dt_s < p.tau_s[e.to]) {
          p.tau_s[e.to] = tn + e.dt_s;
          open.push({tn + e.dt_s, e.to});
        }
      }
    }
  }
  while (!open.empty()) {
    const auto [tt, node] = open.top();
    open.pop();
    if (tt > p.tau_s[node]) continue;
    for (const Edge& e : edges_[node]) {
      if (tt + e.dt_s < p.tau_s[e.to]) {
        p.tau_s[e.to] = tt + e.dt_s;
        open.push({tt + e.dt_s, e.to});
      }
    }
  }
  const double r = vs.radius_m[loc.segment] + loc.fraction * (vs.radius_m[loc.segment + 1] - vs.radius_m[loc.segment]);
  // the vessel's own mean flow where the anatomy knows it: the peak-velocity rule's ratio is
  // the carotid's, and the aorta's flow is far more pulsatile (mean / (peak x area) ~ 0.1)
  const double q_blood = vs.mean_flow_m3_s > 0.0 ? vs.mean_flow_m3_s
                                                 : params_.mean_to_peak_flow * vs.blood_velocity_m_s * M_PI * r * r;
  const double q = params_.injection_rate_m3_s;
  p.c_mix = std::min(params_.max_mix_fraction, q / (q + q_blood));
  p.tau_max_s = 0.0;
  for (double tt : p.tau_s) {
    if (tt != kInf) p.tau_max_s = std::max(p.tau_max_s, tt);
  }
  p.t0_s = t;
  p.t1_s = t + params_.bolus_volume_m3 / q;
  pulses_.push_back(std::move(p));
  return true;
}

void ContrastTransport::stop_injection(double t) {
  if (!pulses_.empty() && pulses_.back().t1_s > t) pulses_.back().t1_s = std::max(t, pulses_.back().t0_s);
}

bool ContrastTransport::injecting(double t) const {
  return !pulses_.empty() && pulses_.back().t0_s <= t && t < pulses_.back().t1_s;
}

double ContrastTransport::volume_used_m3(double t) const {
  double v = volume_before_m3_;
  for (const Pulse& p : pulses_) v += params_.injection_rate_m3_s * std::clamp(t - p.t0_s, 0.0, p.t1_s - p.t0_s);
  return v;
}

double ContrastTransport::transit_time(int vessel, int sample) const {
  return pulses_.empty() ? kInf : pulses_.back().tau_s[offset_[vessel] + sample];
}

void ContrastTransport::update(double t) {
  std::fill(conc_.begin(), conc_.end(), 0.0);
  const double tw = params_.washout_time_constant_s;
  // after the tail has passed the farthest sample by this long, every sample is below
  // kNegligible * c_mix: the pulse is forgotten and its volume kept in the running total
  const double drop_after = tw * std::log(1.0 / kNegligible);
  for (std::size_t k = 0; k < pulses_.size();) {
    const Pulse& p = pulses_[k];
    if (t >= p.t1_s && t - p.t1_s - p.tau_max_s > drop_after) {
      volume_before_m3_ += params_.injection_rate_m3_s * (p.t1_s - p.t0_s);
      pulses_.erase(pulses_.begin() + static_cast<std::ptrdiff_t>(k));
      continue;
    }
    const double dur = p.t1_s - p.t0_s;
    const double plateau = 1.0 - std::exp(-dur / tw);
    for (std::size_t i = 0; i < conc_.size(); ++i) {
      const double s = t - p.t0_s - p.tau_s[i];  // -inf for unreachable samples
      if (!(s > 0.0)) continue;
      const double c = s <= dur ? 1.0 - std::exp(-s / tw) : plateau * std::exp(-(s - dur) / tw);
      conc_[i] += p.c_mix * c;
    }
    ++k;
  }
  max_conc_ = 0.0;
  for (double& c : conc_) {
    c = std::min(c, 1.0);
    max_conc_ = std::max(max_conc_, c);
  }
}

}  // namespace cathlab::render
