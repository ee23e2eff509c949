// anatomy — validation of the input structs and point location in the vessel tree.
#include "cathlab/render/anatomy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cathlab::render {

namespace {

bool finite(const Eigen::Vector3d& p) { return p.allFinite(); }

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument(field + ": " + what);
}

}  // namespace

void validate(const Anatomy& anatomy) {
  const int nv = static_cast<int>(anatomy.vessels.size());
  for (int v = 0; v < nv; ++v) {
    const Vessel& vs = anatomy.vessels[v];
    const std::string f = "vessels[" + std::to_string(v) + "]";
    const std::size_t n = vs.centreline_m.size();
    if (n < 2) fail(f + ".centreline_m", "needs at least 2 samples, has " + std::to_string(n));
    if (vs.radius_m.size() != n) {
      fail(f + ".radius_m", "has " + std::to_string(vs.radius_m.size()) + " entries, centreline has " +
                                std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!finite(vs.centreline_m[i])) fail(f + ".centreline_m[" + std::to_string(i) + "]", "not finite");
      if (!(vs.radius_m[i] > 0.0) || !std::isfinite(vs.radius_m[i])) {
        fail(f + ".radius_m[" + std::to_string(i) + "]", "must be positive and finite");
      }
      if (i > 0 && (vs.centreline_m[i] - vs.centreline_m[i - 1]).norm() < 1e-6) {
        fail(f + ".centreline_m[" + std::to_string(i) + "]", "repeats the previous sample");
      }
    }
    if (vs.parent < -1 || vs.parent >= nv || vs.parent == v) {
      fail(f + ".parent", "index " + std::to_string(vs.parent) + " is not another vessel");
    }
    if (!(vs.blood_velocity_m_s > 0.0) || !std::isfinite(vs.blood_velocity_m_s)) {
      fail(f + ".blood_velocity_m_s", "must be positive and finite");
    }
    if (!(vs.mean_flow_m3_s >= 0.0) || !std::isfinite(vs.mean_flow_m3_s)) {
      fail(f + ".mean_flow_m3_s", "must be zero (unknown) or positive, and finite");
    }
  }
  // parents must form a forest (no cycles)
  for (int v = 0; v < nv; ++v) {
    int p = anatomy.vessels[v].parent;
    for (int hops = 0; p >= 0; ++hops) {
      if (hops > nv) fail("vessels[" + std::to_string(v) + "].parent", "parent chain has a cycle");
      p = anatomy.vessels[p].parent;
    }
  }
}

void validate(const CatheterPose& pose) {
  const int n = static_cast<int>(pose.nodes_m.size());
  if (n < 2) fail("catheter.nodes_m", "needs at least 2 nodes, has " + std::to_string(n));
  for (int i = 0; i < n; ++i) {
    if (!finite(pose.nodes_m[i])) fail("catheter.nodes_m[" + std::to_string(i) + "]", "not finite");
  }
  if (!(pose.outer_radius_m > 0.0) || !std::isfinite(pose.outer_radius_m)) {
    fail("catheter.outer_radius_m", "must be positive and finite");
  }
  if (pose.tip < -1 || pose.tip >= n || pose.tip == 0) {
    fail("catheter.tip", "index " + std::to_string(pose.tip) + " is not a node after the first");
  }
  if (!(pose.tip_marker_length_m >= 0.0) || !std::isfinite(pose.tip_marker_length_m)) {
    fail("catheter.tip_marker_length_m", "must be non-negative and finite");
  }
}

VesselLocation locate(const Anatomy& anatomy, const Eigen::Vector3d& p, double slack) {
  VesselLocation best;
  double best_score = std::numeric_limits<double>::infinity();
  for (int v = 0; v < static_cast<int>(anatomy.vessels.size()); ++v) {
    const Vessel& vs = anatomy.vessels[v];
    for (std::size_t i = 0; i + 1 < vs.centreline_m.size(); ++i) {
      const Eigen::Vector3d a = vs.centreline_m[i];
      const Eigen::Vector3d ab = vs.centreline_m[i + 1] - a;
      const double f = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double dist = (p - (a + f * ab)).norm();
      const double r = vs.radius_m[i] + f * (vs.radius_m[i + 1] - vs.radius_m[i]);
      const double score = dist / r;
      if (score < best_score) {
        best_score = score;
        best = {v, static_cast<int>(i), f, dist};
      }
    }
  }
  if (best_score > slack) best.vessel = -1;
  return best;
}

}  // namespace cathlab::render
