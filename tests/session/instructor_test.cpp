// the instructor view: geometry of the orthographic projection, and what gets drawn where
#include "cathlab/session/instructor.hpp"

#include <gtest/gtest.h>

namespace cathlab::session {
namespace {

render::Anatomy one_tube() {
  render::Anatomy a;
  render::Vessel v;
  v.name = "tube";
  for (int i = 0; i <= 20; ++i) {
    v.centreline_m.push_back({0.0, 0.0, -0.1 + 0.01 * i});
    v.radius_m.push_back(0.01);
  }
  a.vessels.push_back(v);
  return a;
}

TEST(Instructor, FrontViewPutsThePatientsLeftRightAndTheHeadUp) {
  InstructorView v;
  v.elevation_rad = 0.0;
  v.field_m = 0.2;
  const Eigen::Vector2d c = project(v, 200, 100, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(c.x(), 100.0);
  EXPECT_DOUBLE_EQ(c.y(), 50.0);
  // 0.1 m to the patient's left = half the height in pixels to the right (scale = 100 px / 0.2 m)
  EXPECT_NEAR(project(v, 200, 100, {0.1, 0.0, 0.0}).x(), 150.0, 1e-12);
  EXPECT_NEAR(project(v, 200, 100, {0.0, 0.0, 0.1}).y(), 0.0, 1e-12);
  // depth (anterior) does not move the pixel
  EXPECT_NEAR((project(v, 200, 100, {0.0, 0.3, 0.0}) - c).norm(), 0.0, 1e-12);
  // seen from the patient's left (azimuth 90 deg) the anterior direction points left in the image
  v.azimuth_rad = M_PI / 2;
  EXPECT_LT(project(v, 200, 100, {0.0, 0.1, 0.0}).x(), 100.0);
  const ViewBasis b = view_basis(v);
  EXPECT_NEAR(b.right.dot(b.up), 0.0, 1e-12);
  EXPECT_NEAR(b.right.dot(b.toward), 0.0, 1e-12);
  EXPECT_NEAR(b.up.norm(), 1.0, 1e-12);
}

bool orange(const std::uint8_t* p) { return p[0] == 255 && p[1] == 150 && p[2] == 30; }

TEST(Instructor, CatheterAndTipAreDrawnWhereTheyProject) {
  const render::Anatomy a = one_tube();
  InstructorView v;
  v.field_m = 0.25;
  render::Image img;
  draw_instructor(img, 128, 128, a, nullptr, v);
  int orange_px = 0, vessel_px = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 128; ++x) {
      orange_px += orange(img.pixel(x, y)) ? 1 : 0;
      vessel_px += img.pixel(x, y)[0] > 40 ? 1 : 0;
    }
  EXPECT_EQ(orange_px, 0);      // no catheter, no catheter colour
  EXPECT_GT(vessel_px, 100);    // the tube is drawn without contrast
  render::CatheterPose pose;
  pose.nodes_m = {{0.0, 0.0, -0.08}, {0.0, 0.0, -0.02}, {0.0, 0.0, 0.04}};
  draw_instructor(img, 128, 128, a, &pose, v);
  const Eigen::Vector2d tip = project(v, 128, 128, pose.nodes_m.back());
  const std::uint8_t* t = img.pixel(static_cast<int>(tip.x()), static_cast<int>(tip.y()));
  EXPECT_EQ(t[0], 255);
  EXPECT_EQ(t[1], 255);  // white tip marker
  const Eigen::Vector2d mid = project(v, 128, 128, pose.nodes_m[1]);
  EXPECT_TRUE(orange(img.pixel(static_cast<int>(mid.x()), static_cast<int>(mid.y()))));
}

}  // namespace
}  // namespace cathlab::session
