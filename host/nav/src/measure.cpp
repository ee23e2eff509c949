// measure — what the step reports and what the next placement needs: per-node wall distance,
// normal and contact flag (with per-node warm-start hints), midpoint distances (a coarse
// element can bulge out between its nodes), nodal wall forces from the same Gauss rule the rod
// integrates with, and the tip's vessel.
#include <algorithm>
#include <cmath>
#include <limits>

#include "stages.hpp"

namespace cathlab::nav {

namespace {

struct Rule {
  int n;
  double x[4], w[4];
};
const Rule& rule(int n) {
  static const Rule r1{1, {0.5}, {1.0}};
  static const Rule r2{2, {0.5 - 0.28867513459481287, 0.5 + 0.28867513459481287}, {0.5, 0.5}};
  static const Rule r3{3, {0.5 - 0.3872983346207417, 0.5, 0.5 + 0.3872983346207417}, {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0}};
  static const Rule r4{4,
                       {0.5 - 0.4305681557970263, 0.5 - 0.1699905217924281, 0.5 + 0.1699905217924281,
                        0.5 + 0.4305681557970263},
                       {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269}};
  return n <= 1 ? r1 : n == 2 ? r2 : n == 3 ? r3 : r4;
}

inline double node_radius(const Model& m, int i) {
  const int ne = m.rod.nelem();
  double r = m.rod.elem[std::min(i, ne - 1)].radius;
  if (i > 0) r = std::max(r, m.rod.elem[std::min(i - 1, ne - 1)].radius);
  return r;
}

}  // namespace

void measure(const Model& m, State& st, const WallPotential& wall) {
  const rod::RodData& d = st.rod;
  const int f = d.first, hi = m.nnode() - 1;
  StepReport& rep = st.report;
  const double eps = m.settings.contact_distance_m;
  double pen = -1e300;
  int contacts = 0;
  WallSample w;
  // a point whose last exact distance d0 at p0 satisfies d0 + |p - p0| < -eps is neither in
  // contact nor out: keep that upper bound instead of querying (the distance is 1-Lipschitz)
  auto bound = [&](const rod::Vec3& p, const rod::Vec3& p0, double d0) { return d0 + (p - p0).norm(); };
  for (int i = f; i <= hi; ++i) {
    st.wall_force[i].setZero();
    const double b = bound(d.pos[i], st.node_p0[i], st.node_d0[i]);
    if (i != hi && i > f && b < -eps) {
      st.wall_d[i] = b;
      st.contact[i] = 0;
      pen = std::max(pen, b);
      continue;
    }
    const vessel::Hint* h = st.hint[i].vessel >= 0 ? &st.hint[i] : nullptr;
    wall.query(d.pos[i], node_radius(m, i), h, w);
    st.wall_d[i] = w.d;
    st.wall_n[i] = w.normal;
    st.node_p0[i] = d.pos[i];
    st.node_d0[i] = w.behind ? std::numeric_limits<double>::infinity() : w.d;
    if (w.vessel >= 0) st.hint[i] = w.hint;
    st.contact[i] = (i > f && w.d > -eps) ? 1 : 0;
    contacts += st.contact[i];
    if (i > f && !w.behind && w.d > pen) {
      pen = w.d;
      st.max_penetration_from_tip_m = m.catheter.length_m - m.u_node[i];
      st.max_penetration_at_midpoint = false;
    }
    if (i == hi) {
      rep.tip_W = d.pos[i];
      rep.tip_vessel = w.sheath ? -1 : w.vessel;
    }
  }
  for (int i = 0; i < f; ++i) st.wall_force[i].setZero();
  const Rule& r = rule(m.settings.gauss_points);
  for (int e = f; e < hi; ++e) {
    const double rad = st.rodm.elem[e].radius, l = st.rodm.elem[e].length;
    const rod::Vec3 mid = 0.5 * (d.pos[e] + d.pos[e + 1]);
    const double b = bound(mid, st.mid_p0[e], st.mid_d0[e]);
    if (b < -eps) {
      st.mid_d[e] = b;
      pen = std::max(pen, b);
    } else {
      const vessel::Hint* h = st.hint[e].vessel >= 0 ? &st.hint[e] : nullptr;
      wall.query(mid, rad, h, w);
      st.mid_d[e] = w.d;
      st.mid_p0[e] = mid;
      st.mid_d0[e] = w.behind ? std::numeric_limits<double>::infinity() : w.d;
      if (!w.behind && w.d > pen) {  // the sheath lip is not the vessel wall
        pen = w.d;
        st.max_penetration_from_tip_m = m.catheter.length_m - 0.5 * (m.u_node[e] + m.u_node[e + 1]);
        st.max_penetration_at_midpoint = true;
      }
    }
    // nodal wall forces only where the element can reach the wall: every point of the element
    // is within l/2 of an end or the midpoint, so if all three are deeper than l/2 it is free
    if (std::max({st.wall_d[e], st.wall_d[e + 1], st.mid_d[e]}) < -0.5 * l) continue;
    // through the wall's material slots: a sample they prove inside has exactly zero gradient
    // (what the query would return), so it needs no query
    for (int g = 0; g < r.n; ++g) {
      const double s = r.x[g], wl = r.w[g] * l;
      const rod::Vec3 grad = wall.force_gradient(rod::SampleId{e, g, r.n}, (1.0 - s) * d.pos[e] + s * d.pos[e + 1], rad);
      st.wall_force[e] -= wl * (1.0 - s) * grad;
      st.wall_force[e + 1] -= wl * s * grad;
    }
  }
  double fmax = 0.0, fsum = 0.0;
  for (int i = f + 1; i <= hi; ++i) {
    const double fn = st.wall_force[i].norm();
    fmax = std::max(fmax, fn);
    fsum += fn;
  }
  rep.max_penetration_m = pen;
  rep.max_wall_force_n = fmax;
  rep.total_wall_force_n = fsum;
  rep.contact_nodes = contacts;
  rep.inserted_m = st.inserted_m;
  rep.twist_rad = st.twist_rad;
}

}  // namespace cathlab::nav
