// body — the static patient background: soft tissue, lungs and a simple bony landmark set.
//
// Soft tissue is an elliptic cylinder of water along z (the chord has a closed form per pixel);
// lungs, vertebral bodies and ribs are tube polylines with an attenuation *excess* over water
// (negative for aerated lung). Together they set the grey level and the orientation landmarks
// (spine in the midline, ribs sloping down anteriorly); the whole background is formed once per
// C-arm pose and reused every frame.
//
// Attenuation coefficients are effective values for a ~60 keV fluoroscopy beam. Water
// 0.206 /cm at 60 keV is the NIST XCOM value; the bone and lung excesses are rounded from the
// density ratios (trabecular/cortical mix ~1.4 g/cm3, aerated lung ~0.25 g/cm3) and are model
// choices, not measurements.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cathlab/render/carm.hpp"
#include "cathlab/render/tubes.hpp"

namespace cathlab::render {

struct BodyModel {
  Eigen::Vector2d torso_centre_m{0.0, 0.0};       // (x, y) of the torso ellipse [m]
  Eigen::Vector2d torso_half_axes_m{0.16, 0.11};  // lateral, antero-posterior half axes [m]
  double water_mu_per_m = 20.6;                   // soft tissue ~ water at 60 keV [1/m]
  std::vector<TubeSegment> structures;            // lungs, vertebrae, ribs (excess mu)
};

// torso, lungs, spine (T1..L3-ish) and ten rib pairs around a thorax centred on the origin,
// aortic valve at z = 0, spine posterior (y < 0)
BodyModel default_body();

// optical depth of the background for every pixel of the C-arm (width x height floats)
void form_background(const CArm& carm, const BodyModel& body, float* tau);

}  // namespace cathlab::render
