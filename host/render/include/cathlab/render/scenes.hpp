// scenes — a small synthetic aortic arch shared by tests, benchmarks and the demo.
//
// Patient frame W (x left, y anterior, z cranial), aortic valve at the origin. Vessels:
//   0 ascending aorta + arch     r 14 -> 12 mm   1.28 m/s  (§5.1 ascending aorta peak)
//   1 descending aorta           r 11 ->  9 mm   1.17 m/s  (§5.1 descending aorta peak)
//   2 brachiocephalic trunk      r 6.5 mm        0.90 m/s  (no row: between aorta and CCA)
//   3 right common carotid       r 3.5 mm        0.62 m/s  (§5.1 CCA PSV right)
//   4 right subclavian           r 4 mm          0.62 m/s  (no row: CCA value reused)
//   5 left common carotid        r 3.5 mm        0.64 m/s  (§5.1 CCA PSV left)
//   6 left subclavian            r 4 mm          0.62 m/s  (no row: CCA value reused)
// Radii are round numbers in the ranges of REFERENCES.md §3.2-3.3, not a specific patient.
#pragma once

#include <vector>

#include "cathlab/render/anatomy.hpp"

namespace cathlab::render {

Anatomy synthetic_arch();

// a path a catheter follows from the descending aorta (caudal end) over the arch into the
// left common carotid: points every `step_m` from the entry; the catheter of inserted length L
// occupies the last part of the path up to arc length L
std::vector<Eigen::Vector3d> arch_to_lcca_path(const Anatomy& arch, double step_m = 0.004);

// catheter pose with its tip at arc length tip_s_m along `path`, nodes every node_spacing_m back
// to the start of the path
CatheterPose catheter_along(const std::vector<Eigen::Vector3d>& path, double tip_s_m, double node_spacing_m = 0.005);

}  // namespace cathlab::render
