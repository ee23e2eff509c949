// anatomy — the render library's own input structs: vessel centrelines and the catheter pose.
//
// These are deliberately small and plain so that the navigation engine can fill them each
// frame (the lead adapts the vessel/rod types to them at merge). Patient frame W: x towards the
// patient's left, y anterior (up for a supine patient), z cranial; metres throughout.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace cathlab::render {

// one vessel: a sampled centreline with a lumen radius per sample
struct Vessel {
  std::string name;
  std::vector<Eigen::Vector3d> centreline_m;  // (n) sample positions in W [m], n >= 2
  std::vector<double> radius_m;               // (n) lumen radius per sample [m]
  int parent = -1;                            // vessel this one branches off, -1 for a root
  bool flow_toward_end = true;                // blood runs from sample 0 to sample n-1
  double blood_velocity_m_s = 0.5;            // speed of the contrast front in this vessel [m/s]
  // time-mean volume flow [m^3/s] where it is known (it sets how much blood dilutes a bolus
  // injected here); 0: estimated as mean_to_peak_flow x velocity x lumen area (contrast.hpp)
  double mean_flow_m3_s = 0.0;
};

struct Anatomy {
  std::vector<Vessel> vessels;
};

// throws std::invalid_argument naming the field ("vessels[2].radius_m[5]: ...") on bad input
void validate(const Anatomy& anatomy);

// the catheter as the navigation engine sees it: a chain of nodes, tip last or at `tip`
struct CatheterPose {
  std::vector<Eigen::Vector3d> nodes_m;  // (n) node positions in W [m]
  double outer_radius_m = 5.0 / 3.0 * 0.5e-3;  // 5 Fr (REFERENCES.md §1.1: OD = Fr/3 mm)
  int tip = -1;                          // index of the tip node, -1 = last node
  double tip_marker_length_m = 2e-3;     // radio-opaque band at the tip [m]
};

// throws std::invalid_argument naming the field
void validate(const CatheterPose& pose);

// where a point lies in the vessel tree: segment [sample, sample+1] of `vessel`
struct VesselLocation {
  int vessel = -1;          // -1 = not inside any lumen
  int segment = 0;          // index of the first sample of the segment
  double fraction = 0.0;    // 0..1 along the segment
  double distance_m = 0.0;  // distance from the centreline [m]
};

// the lumen that contains p (smallest distance/radius), or vessel = -1 if p is outside all
VesselLocation locate(const Anatomy& anatomy, const Eigen::Vector3d& p_W, double slack = 1.2);

}  // namespace cathlab::render
