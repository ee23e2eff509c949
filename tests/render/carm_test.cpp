// carm — projection against hand-worked geometry for AP, LAO 90 and cranial views.
#include "cathlab/render/carm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace cathlab::render {
namespace {

constexpr int kW = 400;

TEST(CArm, IsocentreProjectsToTheImageCentreAtAnyAngle) {
  for (double lao : {-1.2, -0.5, 0.0, 0.4, 1.5}) {
    for (double cra : {-0.6, 0.0, 0.5}) {
      CArmPose p;
      p.lao_rad = lao;
      p.cranial_rad = cra;
      p.isocentre_m = {0.01, -0.02, 0.05};
      const CArm c(p, kW, kW);
      const auto pr = c.project(p.isocentre_m);
      EXPECT_NEAR(pr.pixel.x(), 0.5 * kW, 1e-9);
      EXPECT_NEAR(pr.pixel.y(), 0.5 * kW, 1e-9);
      EXPECT_NEAR(pr.magnification, p.sid_m / p.sod_m, 1e-12);
    }
  }
}

TEST(CArm, ApViewShowsPatientLeftOnTheRightAndHeadUp) {
  CArmPose p;  // AP, sid 1.0, sod 0.75, field 0.25 m
  const CArm c(p, kW, kW);
  const double m = 1.0 / 0.75, pitch = 0.25 / kW;
  const auto left = c.project({0.02, 0.0, 0.0});
  EXPECT_NEAR(left.pixel.x(), 0.5 * kW + 0.02 * m / pitch, 1e-9);
  EXPECT_NEAR(left.pixel.y(), 0.5 * kW, 1e-9);
  const auto head = c.project({0.0, 0.0, 0.03});
  EXPECT_NEAR(head.pixel.y(), 0.5 * kW - 0.03 * m / pitch, 1e-9);
  // a point 5 cm nearer the source is magnified more: sid / (sod - 0.05)
  const auto near = c.project({0.02, -0.05, 0.0});
  EXPECT_NEAR(near.pixel.x(), 0.5 * kW + 0.02 * (1.0 / 0.70) / pitch, 1e-9);
}

TEST(CArm, Lao90SeesAnteriorOnTheLeft) {
  CArmPose p;
  p.lao_rad = 0.5 * M_PI;  // detector on the patient's left, source on the right
  const CArm c(p, kW, kW);
  EXPECT_NEAR(c.axis().x(), 1.0, 1e-12);
  const double m = 1.0 / 0.75, pitch = 0.25 / kW;
  const auto ant = c.project({0.0, 0.03, 0.0});
  EXPECT_NEAR(ant.pixel.x(), 0.5 * kW - 0.03 * m / pitch, 1e-9);
  // lateral offset is now along the beam: only the magnification changes
  const auto lat = c.project({0.05, 0.0, 0.01});
  EXPECT_NEAR(lat.magnification, 1.0 / 0.80, 1e-12);
  EXPECT_NEAR(lat.pixel.y(), 0.5 * kW - 0.01 * (1.0 / 0.80) / pitch, 1e-9);
}

TEST(CArm, CranialTiltMovesAnteriorStructuresDown) {
  // detector tilted towards the head by b: an anterior point (0, a, 0) sits at v = -a sin b
  CArmPose p;
  p.cranial_rad = 0.3;
  const CArm c(p, kW, kW);
  const double a = 0.04;
  const auto pr = c.project({0.0, a, 0.0});
  const double depth = 0.75 + a * std::cos(0.3);
  const double v = -a * std::sin(0.3) * (1.0 / depth);
  EXPECT_NEAR(pr.pixel.y(), 0.5 * kW - v / (0.25 / kW), 1e-9);
  EXPECT_NEAR(pr.pixel.x(), 0.5 * kW, 1e-9);
}

TEST(CArm, UnprojectIsTheInverseOfProject) {
  CArmPose p;
  p.lao_rad = 0.7;
  p.cranial_rad = -0.25;
  p.field_m = 0.17;
  const CArm c(p, 320, 240);
  const Eigen::Vector3d q(0.03, -0.01, 0.02);
  const auto pr = c.project(q);
  const Ray r = c.unproject(pr.pixel.x(), pr.pixel.y());
  const Eigen::Vector3d to_q = (q - r.origin_m).normalized();
  EXPECT_NEAR((to_q - r.direction).norm(), 0.0, 1e-12);
}

TEST(CArm, BadPoseNamesTheField) {
  CArmPose p;
  p.sod_m = 1.2;
  try {
    CArm c(p, 64, 64);
    FAIL() << "accepted sod > sid";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sod_m"), std::string::npos);
  }
  p = CArmPose{};
  p.cranial_rad = std::nan("");
  EXPECT_THROW(CArm(p, 64, 64), std::invalid_argument);
}

}  // namespace
}  // namespace cathlab::render
