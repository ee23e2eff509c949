// scenes — the synthetic arch built from smooth parametric curves (see header).
#include "cathlab/render/scenes.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace cathlab::render {

namespace {

// n+1 samples of a curve c(u), u in [0, 1], with radius r(u)
Vessel sampled(const char* name, int parent, double velocity, int n, const std::function<Eigen::Vector3d(double)>& c,
               const std::function<double(double)>& r) {
  Vessel v;
  v.name = name;
  v.parent = parent;
  v.blood_velocity_m_s = velocity;
  for (int i = 0; i <= n; ++i) {
    const double u = static_cast<double>(i) / n;
    v.centreline_m.push_back(c(u));
    v.radius_m.push_back(r(u));
  }
  return v;
}

Eigen::Vector3d lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u) { return a + u * (b - a); }

}  // namespace

Anatomy synthetic_arch() {
  Anatomy a;
  // ascending aorta rises from the valve, the arch turns over to the left and backwards
  auto arch = [](double u) -> Eigen::Vector3d {
    if (u < 0.4) return lerp({-0.022, 0.020, 0.0}, {-0.022, 0.012, 0.065}, u / 0.4);
    const double ang = M_PI * (u - 0.4) / 0.6;  // half turn over the top, moving backwards
    return {0.002 - 0.024 * std::cos(ang), 0.012 - 0.026 * (1.0 - std::cos(ang)), 0.065 + 0.030 * std::sin(ang)};
  };
  a.vessels.push_back(sampled("ascending aorta and arch", -1, 1.28, 30, arch, [](double u) { return 0.014 - 0.002 * u; }));
  const Eigen::Vector3d arch_end = a.vessels[0].centreline_m.back();
  a.vessels.push_back(sampled(
      "descending aorta", 0, 1.17, 30,
      [&](double u) -> Eigen::Vector3d { return lerp(arch_end, {0.026, -0.045, -0.27}, u) + Eigen::Vector3d(0.004 * std::sin(M_PI * u), 0.0, 0.0); },
      [](double u) { return 0.011 - 0.002 * u; }));
  // branches leave the top of the arch at about 25%, 50% and 75% of its curved part
  auto on_arch = [&](double frac) { return arch(0.4 + 0.6 * frac); };
  const Eigen::Vector3d bct0 = on_arch(0.3), lcca0 = on_arch(0.5), lsa0 = on_arch(0.68);
  const Eigen::Vector3d bct1 = bct0 + Eigen::Vector3d(-0.014, 0.004, 0.040);
  a.vessels.push_back(sampled("brachiocephalic trunk", 0, 0.90, 8, [&](double u) -> Eigen::Vector3d { return lerp(bct0, bct1, u); },
                              [](double) { return 0.0065; }));
  a.vessels.push_back(sampled(
      "right common carotid", 2, 0.62, 24,
      [&](double u) -> Eigen::Vector3d { return bct1 + Eigen::Vector3d(-0.006 * u, 0.006 * u, 0.15 * u); }, [](double) { return 0.0035; }));
  a.vessels.push_back(sampled(
      "right subclavian", 2, 0.62, 16,
      [&](double u) -> Eigen::Vector3d { return bct1 + Eigen::Vector3d(-0.075 * u, -0.01 * u, 0.02 * std::sin(M_PI * u)); },
      [](double) { return 0.004; }));
  a.vessels.push_back(sampled(
      "left common carotid", 0, 0.64, 28,
      [&](double u) -> Eigen::Vector3d { return lcca0 + Eigen::Vector3d(0.012 * u, 0.004 * u, 0.175 * u); }, [](double) { return 0.0035; }));
  a.vessels.push_back(sampled(
      "left subclavian", 0, 0.62, 18,
      [&](double u) -> Eigen::Vector3d {
        return lsa0 + Eigen::Vector3d(0.085 * u, -0.004 * u, 0.03 * std::sin(0.5 * M_PI * std::min(1.0, 2.0 * u)));
      },
      [](double) { return 0.004; }));
  return a;
}

std::vector<Eigen::Vector3d> arch_to_lcca_path(const Anatomy& a, double step_m) {
  // raw polyline: descending aorta bottom -> top, arch back to the LCCA take-off, LCCA
  std::vector<Eigen::Vector3d> raw;
  const auto& desc = a.vessels[1].centreline_m;
  for (auto it = desc.rbegin(); it != desc.rend(); ++it) raw.push_back(*it);
  const auto& arch = a.vessels[0].centreline_m;
  const Eigen::Vector3d lcca0 = a.vessels[5].centreline_m.front();
  int k_take = 0;
  for (int k = 0; k < static_cast<int>(arch.size()); ++k) {
    if ((arch[k] - lcca0).norm() < (arch[k_take] - lcca0).norm()) k_take = k;
  }
  for (int k = static_cast<int>(arch.size()) - 2; k > k_take; --k) raw.push_back(arch[k]);
  for (const auto& p : a.vessels[5].centreline_m) raw.push_back(p);
  // resample at a constant step
  std::vector<Eigen::Vector3d> out{raw.front()};
  double carry = 0.0;
  for (std::size_t i = 0; i + 1 < raw.size(); ++i) {
    const Eigen::Vector3d d = raw[i + 1] - raw[i];
    const double len = d.norm();
    double s = step_m - carry;
    while (s <= len) {
      out.push_back(raw[i] + d * (s / len));
      s += step_m;
    }
    carry = len - (s - step_m);
  }
  return out;
}

CatheterPose catheter_along(const std::vector<Eigen::Vector3d>& path, double tip_s, double spacing) {
  CatheterPose c;
  // arc length of the path samples
  std::vector<double> s(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  tip_s = std::clamp(tip_s, spacing, s.back());
  auto at = [&](double q) {
    const auto it = std::upper_bound(s.begin(), s.end(), q);
    const std::size_t i = std::clamp<std::size_t>(static_cast<std::size_t>(it - s.begin()), 1, s.size() - 1);
    const double f = (q - s[i - 1]) / std::max(1e-12, s[i] - s[i - 1]);
    return Eigen::Vector3d(path[i - 1] + f * (path[i] - path[i - 1]));
  };
  std::vector<Eigen::Vector3d> rev;
  for (double q = tip_s; q > 0.0; q -= spacing) rev.push_back(at(q));
  rev.push_back(at(0.0));
  c.nodes_m.assign(rev.rbegin(), rev.rend());
  return c;
}

}  // namespace cathlab::render
