// instructor — a simple 3D view for the instructor's second panel: the vessel tree as grey tubes
// and the catheter in orange (tip marker white), seen orthographically from an azimuth around
// the patient's long axis and an elevation, all vessels visible (no contrast needed).
//
// Orthographic: p -> (p - centre) . (right, up), scale = height / field. Painter's order by
// depth along the view axis for the vessel discs (far first), the catheter drawn last so it is
// never hidden (the instructor wants to see it inside the lumen).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cathlab/render/anatomy.hpp"
#include "cathlab/render/image.hpp"

namespace cathlab::session {

struct InstructorView {
  double azimuth_rad = 0.0;     // 0: seen from the front (anterior), + turns towards the patient's left
  double elevation_rad = 0.35;  // looking slightly down from above the head end
  double field_m = 0.35;        // height of the view [m]
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // render frame W [m]
};

struct ViewBasis {
  Eigen::Vector3d right, up, toward;  // toward: from the scene to the viewer
};
ViewBasis view_basis(const InstructorView& v);
// pixel of a point (x right, y down)
Eigen::Vector2d project(const InstructorView& v, int width, int height, const Eigen::Vector3d& p_W);

// draws into img (resized to width x height)
void draw_instructor(render::Image& img, int width, int height, const render::Anatomy& anatomy,
                     const render::CatheterPose* catheter, const InstructorView& v);

}  // namespace cathlab::session
