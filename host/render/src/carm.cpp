// carm — source/detector placement from the angles, and pinhole projection onto the detector.
#include "cathlab/render/carm.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace cathlab::render {

void validate(const CArmPose& p) {
  auto bad = [](const char* f, const char* what) { throw std::invalid_argument(std::string("carm.") + f + ": " + what); };
  if (!std::isfinite(p.lao_rad) || std::abs(p.lao_rad) > M_PI) bad("lao_rad", "must be within [-pi, pi]");
  if (!std::isfinite(p.cranial_rad) || std::abs(p.cranial_rad) >= 0.5 * M_PI) bad("cranial_rad", "must be within (-pi/2, pi/2)");
  if (!(p.sid_m > 0.0) || !std::isfinite(p.sid_m)) bad("sid_m", "must be positive");
  if (!(p.sod_m > 0.0) || !(p.sod_m < p.sid_m)) bad("sod_m", "must be positive and less than sid_m");
  if (!(p.field_m > 0.0) || !std::isfinite(p.field_m)) bad("field_m", "must be positive");
  if (!p.isocentre_m.allFinite()) bad("isocentre_m", "not finite");
}

CArm::CArm(const CArmPose& pose, int width_px, int height_px) : pose_(pose), width_(width_px), height_(height_px) {
  validate(pose);
  if (width_px < 8 || height_px < 8) throw std::invalid_argument("carm: image must be at least 8x8 pixels");
  pitch_ = pose.field_m / static_cast<double>(std::max(width_px, height_px));
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(-pose.lao_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pose.cranial_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  d_ = R * Eigen::Vector3d::UnitY();
  u_ = R * Eigen::Vector3d::UnitX();
  v_ = R * Eigen::Vector3d::UnitZ();
  source_ = pose.isocentre_m - pose.sod_m * d_;
  detector_ = pose.isocentre_m + (pose.sid_m - pose.sod_m) * d_;
}

Projection CArm::project(const Eigen::Vector3d& p) const {
  Projection out;
  const Eigen::Vector3d sp = p - source_;
  out.depth_m = sp.dot(d_);
  out.in_front = out.depth_m > 1e-9;
  if (!out.in_front) return out;
  out.magnification = pose_.sid_m / out.depth_m;
  const Eigen::Vector3d q = sp * out.magnification;  // on the detector plane, relative to the source
  const Eigen::Vector3d rel = source_ + q - detector_;
  out.pixel = {0.5 * width_ + rel.dot(u_) / pitch_, 0.5 * height_ - rel.dot(v_) / pitch_};
  return out;
}

Eigen::Vector3d CArm::detector_point(double x, double y) const {
  return detector_ + (x - 0.5 * width_) * pitch_ * u_ - (y - 0.5 * height_) * pitch_ * v_;
}

Ray CArm::unproject(double x, double y) const {
  return {source_, (detector_point(x, y) - source_).normalized()};
}

}  // namespace cathlab::render
