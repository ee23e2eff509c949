// carm — C-arm geometry: a point source and a flat square detector around an isocentre.
//
// Angles follow the cath-lab habit: primary angle LAO (+) / RAO (-) rotates the detector about
// the patient's long axis towards the patient's left; secondary angle cranial (+) / caudal (-)
// tilts it towards the head. With both zero (AP) the source is posterior, the detector anterior,
// and the image shows the patient's left on the right and the head at the top.
//
//   d = Rz(-lao) Rx(cranial) y    (source -> detector axis)
//   source S = iso - sod d,  detector centre D = iso + (sid - sod) d
//
// Pixels: x to the right, y down, pixel centres at i + 0.5; the detector field (zoom) is the
// side of the square that the width x height grid spans.
#pragma once

#include <Eigen/Core>

namespace cathlab::render {

struct CArmPose {
  double lao_rad = 0.0;        // + LAO, - RAO [rad]
  double cranial_rad = 0.0;    // + cranial, - caudal [rad]
  double sid_m = 1.0;          // source-image distance [m]
  double sod_m = 0.75;         // source-isocentre distance [m]
  double field_m = 0.25;       // detector field of view (zoom), side of the square [m]
  Eigen::Vector3d isocentre_m = Eigen::Vector3d::Zero();  // table position: isocentre in W [m]
  bool operator==(const CArmPose&) const = default;
};

// throws std::invalid_argument naming the field
void validate(const CArmPose& pose);

struct Projection {
  Eigen::Vector2d pixel;    // (x right, y down) in pixels
  double depth_m = 0.0;     // distance from the source along the central axis [m]
  double magnification = 0.0;  // sid / depth
  bool in_front = false;    // the point lies between source and detector side of the source
};

struct Ray {
  Eigen::Vector3d origin_m;   // the source, in W
  Eigen::Vector3d direction;  // unit
};

class CArm {
 public:
  CArm(const CArmPose& pose, int width_px, int height_px);

  const CArmPose& pose() const { return pose_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double pixel_pitch_m() const { return pitch_; }  // at the detector

  const Eigen::Vector3d& source() const { return source_; }
  const Eigen::Vector3d& detector_centre() const { return detector_; }
  const Eigen::Vector3d& axis() const { return d_; }   // source -> detector
  const Eigen::Vector3d& image_right() const { return u_; }
  const Eigen::Vector3d& image_up() const { return v_; }

  Projection project(const Eigen::Vector3d& p_W) const;
  Ray unproject(double x_px, double y_px) const;
  // the detector point (in W) of a pixel position
  Eigen::Vector3d detector_point(double x_px, double y_px) const;

 private:
  CArmPose pose_;
  int width_, height_;
  double pitch_;
  Eigen::Vector3d d_, u_, v_, source_, detector_;
};

}  // namespace cathlab::render
