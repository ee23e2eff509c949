// adapt — nav/vessel types to the render library's input structs.
//
// Frames: the vessel scene is patient LPS (+x left, +y posterior, +z head); render's W is
// +x left, +y anterior, +z head with the same origin (aortic root at z = 0, the body model's
// valve). The same physical point is (x, -y, z) in render's frame: a relabelling, not a mirror.
#pragma once

#include <Eigen/Core>

#include "cathlab/nav/engine.hpp"
#include "cathlab/render/anatomy.hpp"
#include "cathlab/render/carm.hpp"
#include "cathlab/vessel/scene.hpp"

namespace cathlab::session {

inline Eigen::Vector3d lps_to_render(const Eigen::Vector3d& p) { return {p.x(), -p.y(), p.z()}; }

// peak blood velocity by vessel name (REFERENCES 5.1: ascending 1.28, descending 1.17, CCA
// 0.62/0.64 m/s; subclavian, trunk, iliac and femoral rows are not there: 0.62, 0.9, 1.0, 0.9
// are estimates between the listed ones)
double blood_velocity_for(const std::string& vessel_name);

// time-mean volume flow [m^3/s] by vessel name where a figure is known, 0 elsewhere (the
// contrast model then estimates it from the peak velocity):
//   ascending aorta and arch: the cardiac output, 5.0 L/min (resting adult: HR 70 x SV 70 mL,
//     PhysiologyWeb; CMR cardiac index 3.1-3.3 L/min/m^2, Carlsson et al., JCMR 2012;14:51);
//   common carotid: 415 mL/min (REFERENCES 5.1, PMID 9356614);
//   descending and abdominal aorta: the output less both common carotids and both subclavians
//     (250 mL/min each, our estimate for resting arms) = 3.67 L/min; the renal and visceral
//     branches are not taken off the abdominal aorta (the scenes do not carry them).
// The velocity rule would give the arch ~190 mL/s against the ~83 mL/s the heart pumps, and
// dilute an aortogram twice too much.
double mean_flow_for(const std::string& vessel_name);

// every vessel sampled every spacing_m along its centreline (ends included)
render::Anatomy to_anatomy(const vessel::Scene& scene, double spacing_m = 2e-3);

// the catheter's active nodes (first_node() .. tip) in render's frame; out keeps its capacity
void to_pose(const nav::Engine& engine, render::CatheterPose& out);

// the scene's default C-arm (angles, distances, isocentre)
render::CArmPose carm_from_scene(const vessel::Scene& scene);

}  // namespace cathlab::session
