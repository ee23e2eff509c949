// builtin — scenes made in code: the paper's Y-tube, simple test tubes, a parametric aortic arch
// with the femoral access path, and synthetic trees of any size (for benchmarks and tests).
// Dimensions cite rows of docs/references.md; see docs/vessel.md for the list.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cathlab/vessel/scene.hpp"

namespace cathlab::vessel {

// the paper's Y-tube test case (Section 5, Figs. 4–7): tube radius 1 unit, catheter 10 units.
// The paper gives neither the angle nor the lengths; these are ours, stated here.
struct YTubeParams {
  double unit_m = 0.01;         // 1 unit = 10 mm: tube radius 10 mm, catheter 100 mm
  double trunk_units = 6.0;     // trunk length
  double branch_units = 6.0;    // each branch's length from the junction
  double half_angle_deg = 30.0; // each branch's angle from the trunk axis (60 degrees between)
};
SceneDef y_tube_scene(const YTubeParams& p = {});

// straight tube along +z
SceneDef straight_tube_scene(double length_m = 0.2, double radius_m = 0.004);

// constant-curvature tube: a circular arc of radius bend_radius_m sweeping sweep_deg in z = 0
SceneDef torus_tube_scene(double bend_radius_m = 0.05, double radius_m = 0.005, double sweep_deg = 270.0);

// aortic arch types by the drop from the top of the arch to the brachiocephalic origin,
// in diameters of the left common carotid: I < 1, II 1–2, III > 2 (REFERENCES 3.1)
enum class ArchType { I, II, III };
SceneDef aortic_arch_scene(ArchType type = ArchType::I);

// a deterministic synthetic tree of n gently curved vessels (a trunk with side branches that
// branch again), each about 60 mm long, radii 2–6 mm; for benchmarks and scaling tests
TreeDef synthetic_tree(int nvessels);

// names accepted by builtin_scene_def: y_tube, straight_tube, torus_tube, aortic_arch_I,
// aortic_arch_II, aortic_arch_III (aortic_arch = type I), synthetic_<n>
std::vector<std::string> builtin_scene_names();
SceneDef builtin_scene_def(std::string_view name);  // throws vessel::Error for an unknown name

}  // namespace cathlab::vessel
