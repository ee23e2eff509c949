// scene — a vessel tree plus where the sheath enters and how the C-arm looks at it.
//
// A SceneDef is plain data (from a builtin maker or a scene file, see host/vesselio); a Scene is
// its validated, built form: the const Tree, the access point resolved to a vessel and s, and the
// display defaults. World frame W is patient LPS: +x towards the patient's left, +y posterior,
// +z superior (head); SI units.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cathlab/vessel/tree.hpp"

namespace cathlab::vessel {

// C-arm pose and imaging geometry defaults
struct CArm {
  double lao_deg = 0;       // rotation about the patient's long axis: + LAO, - RAO [deg]
  double cranial_deg = 0;   // angulation: + cranial, - caudal [deg]
  double sid_m = 1.0;       // source-to-image distance [m]
  double sod_m = 0.75;      // source-to-isocentre distance [m]
  double detector_m = 0.30; // detector side length (square) [m]
  std::optional<Eigen::Vector3d> isocentre_W;  // [m]; default: centre of the tree's bounds
};

struct Display {
  int width_px = 1024;
  int height_px = 1024;
  double frame_rate_hz = 15;  // fluoroscopy pulse rate [Hz]
};

struct SceneDef {
  std::string name;
  std::string description;
  TreeDef tree;
  Eigen::Vector3d access_p_W = Eigen::Vector3d::Zero();    // sheath tip [m]
  Eigen::Vector3d access_dir_W = Eigen::Vector3d::UnitZ(); // insertion direction (normalised on build)
  std::optional<double> catheter_length_m;                 // suggested catheter length [m]
  CArm c_arm;
  Display display;
};

// the sheath: where the catheter enters the tree
struct AccessPoint {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    // [m]
  Eigen::Vector3d dir_W = Eigen::Vector3d::UnitZ(); // unit insertion direction
  int vessel = -1;       // vessel holding p
  double s_m = 0;        // its centreline parameter nearest to p [m]
};

struct Scene {
  std::string name;
  std::string description;
  Tree tree;
  AccessPoint access;
  std::optional<double> catheter_length_m;
  CArm c_arm;  // isocentre always set after build
  Display display;
  std::vector<std::string> warnings;  // from the tree build and the scene checks
};

// validates (throws vessel::Error naming the field) and builds
Scene build_scene(const SceneDef& def);

}  // namespace cathlab::vessel
