// tree — validation and building of a vessel tree; sampling for drawing.
#include "cathlab/vessel/tree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <Eigen/Geometry>

#include "cathlab/vessel/error.hpp"
#include "index.hpp"

namespace cathlab::vessel {

namespace {

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

std::string where(int i, const std::string& name) {
  return "vessels[" + std::to_string(i) + "] '" + name + "'";
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// largest r kappa and |dr/ds| on each segment, by sampling (curvature of a cubic is smooth)
struct SegCheck {
  double ratio = 0, s_at = 0, kappa = 0, r = 0;
  double slope = 0, s_slope = 0;
};

SegCheck check_segment(const Centreline& line, int k) {
  SegCheck out;
  const Segment& sg = line.segment(k);
  constexpr int kSamples = 32;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = sg.s0 + sg.h * i / kSamples;
    const CurvePoint cp = line.eval_segment(k, s);
    const double sp = cp.dc.norm();
    const double kappa = cp.dc.cross(cp.ddc).norm() / (sp * sp * sp);
    const double ratio = cp.r * kappa;
    if (ratio > out.ratio) {
      out.ratio = ratio;
      out.s_at = s;
      out.kappa = kappa;
      out.r = cp.r;
    }
    const double slope = std::abs(cp.dr) / sp;
    if (slope > out.slope) {
      out.slope = slope;
      out.s_slope = s;
    }
  }
  return out;
}

}  // namespace

Tree::Tree() = default;
Tree::~Tree() = default;
Tree::Tree(Tree&&) noexcept = default;
Tree& Tree::operator=(Tree&&) noexcept = default;
Tree::Tree(const Tree& o)
    : vessels_(o.vessels_),
      index_(o.index_ ? std::make_unique<detail::Index>(*o.index_) : nullptr),
      options_(o.options_),
      lo_(o.lo_),
      hi_(o.hi_) {}
Tree& Tree::operator=(const Tree& o) {
  if (this != &o) *this = Tree(o);
  return *this;
}

int Tree::piece_count() const { return index_ ? static_cast<int>(index_->pieces.size()) : 0; }

int Tree::find(std::string_view name) const {
  for (int i = 0; i < size(); ++i)
    if (vessels_[i].name == name) return i;
  return -1;
}

Tree Tree::build(const TreeDef& def, std::vector<std::string>* warnings) {
  auto warn = [&](const std::string& w) {
    if (warnings) warnings->push_back(w);
  };
  if (def.vessels.empty()) throw Error("vessels: a tree needs at least one vessel");
  if (!(def.clamp_ratio > 0.0 && def.clamp_ratio < 1.0)) throw Error("clamp_ratio: must lie in (0, 1)");
  if (!(def.wall_alpha >= 0.0) || !std::isfinite(def.wall_alpha)) throw Error("wall_alpha: must be finite and >= 0");

  Tree tree;
  tree.options_.alpha = def.wall_alpha;
  const int nv = static_cast<int>(def.vessels.size());
  std::map<std::string, int> by_name;
  for (int i = 0; i < nv; ++i) {
    const VesselDef& vd = def.vessels[i];
    const std::string at = where(i, vd.name);
    if (vd.name.empty()) throw Error("vessels[" + std::to_string(i) + "].name: must not be empty");
    if (!by_name.emplace(vd.name, i).second) throw Error(at + ".name: duplicate vessel name");
    if (vd.points_m.size() < 2) throw Error(at + ".points: need at least 2 control points");
    if (vd.radii_m.size() != vd.points_m.size())
      throw Error(at + ".radii: " + std::to_string(vd.radii_m.size()) + " radii for " +
                  std::to_string(vd.points_m.size()) + " points");
    for (size_t k = 0; k < vd.points_m.size(); ++k) {
      if (!finite(vd.points_m[k])) throw Error(at + ".points[" + std::to_string(k) + "]: not a finite point");
      if (!(vd.radii_m[k] > 0.0) || !std::isfinite(vd.radii_m[k]))
        throw Error(at + ".radii[" + std::to_string(k) + "]: radius must be finite and > 0");
      if (k > 0 && (vd.points_m[k] - vd.points_m[k - 1]).norm() < 1e-9)
        throw Error(at + ".points[" + std::to_string(k) + "]: coincides with the previous point");
    }
    // physiological bounds that also bound the index's cost (pieces ~ length / smallest radius):
    // found by the scene fuzzer, a 32 km control point made the index build take ~20 s
    double chord_m = 0.0;
    for (size_t k = 1; k < vd.points_m.size(); ++k) chord_m += (vd.points_m[k] - vd.points_m[k - 1]).norm();
    if (chord_m > kMaxVesselLength_m)
      throw Error(at + ".points: the centreline is " + fmt("%.3g m", chord_m) + " long; a vessel longer than " +
                  fmt("%.1f m", kMaxVesselLength_m) + " is not anatomy (check the units)");
    for (size_t k = 0; k < vd.radii_m.size(); ++k)
      if (vd.radii_m[k] < kMinRadius_m)
        throw Error(at + ".radii[" + std::to_string(k) + "]: radius " + fmt("%.3g mm", vd.radii_m[k] * 1e3) +
                    " is below " + fmt("%.3g mm", kMinRadius_m * 1e3) + " (check the units)");
    for (const auto* t : {&vd.tangent_start, &vd.tangent_end})
      if (*t && (!finite(**t) || (*t)->norm() < 1e-12))
        throw Error(at + (t == &vd.tangent_start ? ".tangent_start" : ".tangent_end") +
                    ": must be a finite non-zero direction");
  }

  // topology: parents by name, no cycles
  tree.vessels_.resize(nv);
  for (int i = 0; i < nv; ++i) {
    const VesselDef& vd = def.vessels[i];
    Vessel& v = tree.vessels_[i];
    v.name = vd.name;
    v.flow = vd.flow;
    if (!vd.parent.empty()) {
      auto it = by_name.find(vd.parent);
      if (it == by_name.end()) throw Error(where(i, vd.name) + ".parent: no vessel named '" + vd.parent + "'");
      if (it->second == i) throw Error(where(i, vd.name) + ".parent: a vessel cannot be its own parent");
      v.parent = it->second;
    }
  }
  for (int i = 0; i < nv; ++i) {
    int j = i, steps = 0;
    while (j >= 0 && steps <= nv) j = tree.vessels_[j].parent, ++steps;
    if (j >= 0) throw Error(where(i, def.vessels[i].name) + ".parent: the parent chain forms a cycle");
    if (tree.vessels_[i].parent >= 0) tree.vessels_[tree.vessels_[i].parent].children.push_back(i);
  }

  // centrelines, with the radius-vs-curvature check (clamping the radii if asked)
  for (int i = 0; i < nv; ++i) {
    const VesselDef& vd = def.vessels[i];
    const std::string at = where(i, vd.name);
    std::vector<double> radii = vd.radii_m;
    Vessel& v = tree.vessels_[i];
    for (int round = 0;; ++round) {
      v.line = Centreline::fit(vd.points_m, radii, vd.tangent_start, vd.tangent_end);
      bool changed = false;
      v.max_r_kappa = 0;
      for (int k = 0; k < v.line.segment_count(); ++k) {
        const SegCheck c = check_segment(v.line, k);
        v.max_r_kappa = std::max(v.max_r_kappa, c.ratio);
        if (c.slope >= 1.0)
          throw Error(at + ".radii[" + std::to_string(k) + ".." + std::to_string(k + 1) +
                      "]: radius changes faster than the centreline advances (|dr/ds| = " + fmt("%.2f", c.slope) +
                      " at s = " + fmt("%.1f mm", c.s_slope * 1e3) + "); the tube wall folds over");
        if (c.ratio >= 1.0 || (round > 0 && c.ratio > def.clamp_ratio + 1e-6)) {
          const std::string msg = at + ".radii[" + std::to_string(k) + ".." + std::to_string(k + 1) + "]: radius " +
                                  fmt("%.2f mm", c.r * 1e3) + " exceeds the centreline's radius of curvature " +
                                  fmt("%.2f mm", 1e3 / c.kappa) + " at s = " + fmt("%.1f mm", c.s_at * 1e3);
          if (def.radius_policy == RadiusPolicy::reject) throw Error(msg);
          if (round >= 30) throw Error(msg + " (clamping did not converge)");
          // shrink both control radii of the segment towards clamp_ratio / kappa
          const double target = def.clamp_ratio / c.kappa;
          for (int j : {k, k + 1}) {
            if (radii[j] > target) {
              radii[j] = std::max(target, 0.5 * radii[j]);
              changed = true;
            }
          }
        }
      }
      if (!changed) break;
    }
    for (size_t k = 0; k < radii.size(); ++k)
      if (radii[k] != vd.radii_m[k])
        warn(at + ".radii[" + std::to_string(k) + "]: clamped from " + fmt("%.2f mm", vd.radii_m[k] * 1e3) + " to " +
             fmt("%.2f mm", radii[k] * 1e3) + " (radius of curvature)");
    if (v.max_r_kappa > def.warn_ratio)
      warn(at + ": radius reaches " + fmt("%.0f%%", v.max_r_kappa * 100) +
           " of the centreline's radius of curvature; the wall is nearly folded there");
    v.length_m = v.line.arc_length_total();
    v.r_min_m = *std::min_element(radii.begin(), radii.end());
    v.r_max_m = *std::max_element(radii.begin(), radii.end());
  }

  tree.index_ = std::make_unique<detail::Index>(detail::Index::build(tree.vessels_));
  const detail::Node& root = tree.index_->nodes[0];
  tree.lo_ = root.lo.array() - root.r_max;
  tree.hi_ = root.hi.array() + root.r_max;

  // a child must start inside its parent's tube; record where it attaches
  for (int i = 0; i < nv; ++i) {
    Vessel& v = tree.vessels_[i];
    if (v.parent < 0) continue;
    const Eigen::Vector3d p0 = v.line.position(0.0);
    const detail::Foot f = detail::nearest_on_vessel(tree.vessels_, *tree.index_, v.parent, p0);
    if (f.g > 1e-9)
      throw Error(where(i, v.name) + ".points[0]: lies " + fmt("%.2f mm", f.g * 1e3) + " outside its parent '" +
                  tree.vessels_[v.parent].name + "'");
    v.parent_s_m = f.s;
  }
  return tree;
}

std::vector<CentrelineSample> Tree::sample(int vessel, double spacing_m) const {
  std::vector<CentrelineSample> out;
  if (vessel < 0 || vessel >= size() || !(spacing_m > 0.0)) return out;
  const Vessel& v = vessels_[vessel];
  const int n = std::max(1, static_cast<int>(std::ceil(v.length_m / spacing_m)));
  out.reserve(n + 1);
  for (int i = 0; i <= n; ++i) {
    CentrelineSample cs;
    cs.arc_m = v.length_m * i / n;
    cs.s_m = (i == n) ? v.line.s_end() : v.line.param_at_arc_length(cs.arc_m);
    const CurvePoint cp = v.line.eval(cs.s_m);
    cs.p_W = cp.c;
    cs.tangent_W = cp.dc.normalized();
    cs.r_m = cp.r;
    out.push_back(cs);
  }
  return out;
}

}  // namespace cathlab::vessel
