// png — a rendered frame survives a write/read round trip bit for bit; errors name the path.
#include "cathlab/render_io/png.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "cathlab/render/fluoroscope.hpp"
#include "cathlab/render/scenes.hpp"

namespace cathlab::render_io {
namespace {

TEST(Png, RenderedFrameRoundTripsExactly) {
  const render::Anatomy arch = render::synthetic_arch();
  render::Fluoroscope f(arch, 160, 120);  // non-square, noisy, with HUD
  const auto path_pts = render::arch_to_lcca_path(arch);
  const render::CatheterPose cath = render::catheter_along(path_pts, 0.3);
  render::FrameInput in;
  in.catheter = &cath;
  in.fluoro_pedal = true;
  in.carm.isocentre_m = {0.0, 0.0, 0.05};
  const render::Image& img = f.render(in);
  const auto file = std::filesystem::temp_directory_path() / "cathlab_png_roundtrip.png";
  write_png(file.string(), img);
  const render::Image back = read_png(file.string());
  EXPECT_EQ(back.width, 160);
  EXPECT_EQ(back.height, 120);
  EXPECT_EQ(back.rgba, img.rgba);
  std::filesystem::remove(file);
}

TEST(Png, ErrorsNameThePath) {
  try {
    read_png("/nonexistent/dir/x.png");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.png"), std::string::npos);
  }
  render::Image bad;
  bad.width = 4;
  bad.height = 4;  // no pixels
  EXPECT_THROW(write_png("/tmp/never.png", bad), std::runtime_error);
}

}  // namespace
}  // namespace cathlab::render_io
