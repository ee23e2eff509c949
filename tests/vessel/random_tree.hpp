// random_tree — random curved vessel trees for tests (shared by the vessel test files).
#pragma once

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "cathlab/vessel/error.hpp"
#include "cathlab/vessel/tree.hpp"

namespace cathlab::vessel::testing {

// a wandering centreline: steps of step_m, each turning by up to max_turn_rad
inline VesselDef random_vessel(std::mt19937& rng, const std::string& name, Eigen::Vector3d p, Eigen::Vector3d dir,
                               int npoints, double step_m, double r0_m, double r1_m, double max_turn_rad) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VesselDef v;
  v.name = name;
  dir.normalize();
  for (int i = 0; i < npoints; ++i) {
    v.points_m.push_back(p);
    const double f = npoints > 1 ? double(i) / (npoints - 1) : 0.0;
    v.radii_m.push_back(r0_m + (r1_m - r0_m) * f);
    // turn about a random axis normal to dir
    Eigen::Vector3d axis = dir.cross(Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
    dir = Eigen::AngleAxisd(max_turn_rad * std::abs(u(rng)), axis) * dir;
    p += step_m * dir;
  }
  return v;
}

// a tree of nvessels: a root and children started at random points of earlier vessels;
// retried until it passes validation (radius below the radius of curvature)
inline TreeDef random_tree_def(unsigned seed, int nvessels, double scale_m = 0.01) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    TreeDef def;
    def.vessels.push_back(random_vessel(rng, "v0", Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 8, scale_m,
                                        0.3 * scale_m, 0.22 * scale_m, 0.5));
    for (int i = 1; i < nvessels; ++i) {
      const int parent = std::uniform_int_distribution<int>(0, i - 1)(rng);
      const VesselDef& pv = def.vessels[parent];
      const int k = std::uniform_int_distribution<int>(1, static_cast<int>(pv.points_m.size()) - 1)(rng);
      const Eigen::Vector3d start = pv.points_m[k];
      const Eigen::Vector3d along = (pv.points_m[k] - pv.points_m[k - 1]).normalized();
      Eigen::Vector3d side = along.cross(Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).normalized();
      const Eigen::Vector3d dir = (along + 1.2 * side).normalized();
      const double r0 = std::min(pv.radii_m[k] * 0.8, 0.25 * scale_m);
      VesselDef c = random_vessel(rng, std::string("v").append(std::to_string(i)), start, dir, 5, 0.8 * scale_m, r0, 0.7 * r0, 0.5);
      c.parent = pv.name;
      def.vessels.push_back(c);
    }
    try {
      (void)Tree::build(def);
      return def;
    } catch (const Error&) {
      // curled too tightly somewhere: draw again
    }
  }
}

}  // namespace cathlab::vessel::testing
