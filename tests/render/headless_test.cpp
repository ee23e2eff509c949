// headless — the demo script writes the frames it says and a summary that matches them.
#include "cathlab/render_io/headless.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "cathlab/render/scenes.hpp"
#include "cathlab/render_io/png.hpp"

namespace cathlab::render_io {
namespace {

TEST(Headless, DemoScriptWritesFramesAndSummary) {
  const render::Anatomy arch = render::synthetic_arch();
  const auto script = arch_demo_script(arch, 40);
  HeadlessOptions opt;
  opt.out_dir = (std::filesystem::temp_directory_path() / "cathlab_headless_test").string();
  std::filesystem::remove_all(opt.out_dir);
  opt.width = opt.height = 128;
  opt.png_every = 4;
  const auto res = run_headless(arch, script, opt);
  EXPECT_EQ(res.frames, 40);
  EXPECT_EQ(res.pngs, 10);
  std::ifstream is(res.summary_path);
  const auto j = nlohmann::json::parse(is);
  EXPECT_EQ(j["frames"], 40);
  ASSERT_EQ(j["per_frame"].size(), 40u);
  int live = 0, injecting = 0, roadmap = 0;
  for (const auto& f : j["per_frame"]) {
    live += f["live"].get<bool>();
    injecting += f["injecting"].get<bool>();
    roadmap += f["roadmap"].get<bool>();
    if (f.contains("png")) {
      const auto img = read_png((std::filesystem::path(opt.out_dir) / f["png"].get<std::string>()).string());
      EXPECT_EQ(img.width, 128);
    }
  }
  // the script releases the pedal for 6% of the frames, injects, and ends on the roadmap
  EXPECT_LT(live, 40);
  EXPECT_GT(live, 30);
  EXPECT_GT(injecting, 0);
  EXPECT_GT(roadmap, 0);
  EXPECT_GT(j["contrast_used_ml"].get<double>(), 0.0);
  // the tip climbs: its image row at the end is above (smaller y) where it started in AP
  EXPECT_LT(j["per_frame"][19]["tip_px"][1].get<double>(), j["per_frame"][0]["tip_px"][1].get<double>());
  std::filesystem::remove_all(opt.out_dir);
}

TEST(Headless, BadOptionsNameTheField) {
  const render::Anatomy arch = render::synthetic_arch();
  HeadlessOptions opt;
  EXPECT_THROW(run_headless(arch, {}, opt), std::invalid_argument);  // no out_dir
  opt.out_dir = "/tmp/x";
  opt.png_every = 0;
  EXPECT_THROW(run_headless(arch, {}, opt), std::invalid_argument);
  EXPECT_THROW(arch_demo_script(arch, 0), std::invalid_argument);
}

}  // namespace
}  // namespace cathlab::render_io
