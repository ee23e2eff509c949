// test_scenes — a small Y-shaped tree with an upstream side branch, shared by the render tests.
#pragma once

#include "cathlab/render/anatomy.hpp"

namespace cathlab::render::testing {

// 0 trunk: flows up z from -0.06 to 0 (r 5 mm, 0.5 m/s)
// 1 left branch: from the trunk end up-left (r 3 mm, 0.4 m/s)
// 2 right branch: from the trunk end up-right (r 3 mm, 0.4 m/s)
// 3 side branch: leaves the trunk at z = -0.04 to the right (r 2.5 mm, 0.3 m/s)
// 4 vein-like vessel draining into the trunk at z = -0.05 (flow towards its start)
inline Anatomy y_tree() {
  Anatomy a;
  auto line = [](Eigen::Vector3d p0, Eigen::Vector3d p1, int n, double r, int parent, double u, bool fwd) {
    Vessel v;
    v.parent = parent;
    v.blood_velocity_m_s = u;
    v.flow_toward_end = fwd;
    for (int i = 0; i <= n; ++i) {
      v.centreline_m.push_back(p0 + (p1 - p0) * (static_cast<double>(i) / n));
      v.radius_m.push_back(r);
    }
    return v;
  };
  a.vessels.push_back(line({0, 0, -0.06}, {0, 0, 0}, 12, 0.005, -1, 0.5, true));
  a.vessels.push_back(line({0, 0, 0}, {-0.03, 0, 0.04}, 10, 0.003, 0, 0.4, true));
  a.vessels.push_back(line({0, 0, 0}, {0.03, 0, 0.04}, 10, 0.003, 0, 0.4, true));
  a.vessels.push_back(line({0, 0, -0.04}, {0.04, 0, -0.035}, 8, 0.0025, 0, 0.3, true));
  a.vessels.push_back(line({0, 0, -0.05}, {-0.04, 0, -0.06}, 8, 0.0025, 0, 0.3, false));
  return a;
}

}  // namespace cathlab::render::testing
