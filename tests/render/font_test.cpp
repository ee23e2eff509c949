// font — glyph coverage and that drawn text puts exactly the glyph bits on the image.
#include "cathlab/render/font.hpp"

#include <gtest/gtest.h>

#include <bitset>
#include <set>
#include <string>

#include "cathlab/render/hud.hpp"

namespace cathlab::render {
namespace {

TEST(Font, EveryHudCharacterHasADistinctGlyph) {
  const std::string chars = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ .:-+/%!()";
  std::set<std::string> seen;
  for (char c : chars) {
    unsigned char rows[kGlyphHeight];
    EXPECT_TRUE(glyph_rows(c, rows)) << c;
    std::string key(reinterpret_cast<char*>(rows), kGlyphHeight);
    EXPECT_TRUE(seen.insert(key).second) << "glyph of '" << c << "' repeats another";
  }
  unsigned char rows[kGlyphHeight];
  EXPECT_FALSE(glyph_rows('~', rows));
  EXPECT_TRUE(glyph_rows('a', rows));  // lower case maps to upper case
}

TEST(Font, DrawnInkEqualsGlyphBitsTimesScaleSquared) {
  const std::string text = "FLUORO 12:34";
  for (int scale : {1, 2, 3}) {
    Image img;
    img.resize(300, 40);
    draw_text(img, 3, 5, text, Rgba{255, 0, 0, 255}, scale);
    int ink = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) ink += img.pixel(x, y)[0] == 255 ? 1 : 0;
    int bits = 0;
    for (char c : text) {
      unsigned char rows[kGlyphHeight];
      glyph_rows(c, rows);
      for (unsigned char r : rows) bits += static_cast<int>(std::bitset<8>(r).count());
    }
    EXPECT_EQ(ink, bits * scale * scale) << "scale " << scale;
  }
}

TEST(Font, TextIsClippedAtTheImageEdge) {
  Image img;
  img.resize(20, 10);
  draw_text(img, 15, 6, "WWWW", Rgba{255, 255, 255, 255}, 2);  // mostly outside: must not crash
  draw_text(img, -30, -30, "X", Rgba{255, 255, 255, 255}, 1);
  SUCCEED();
}

// pixels of the HUD's warning red in rows [y0, y1) of the right half
int count_red(const Image& img, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = img.width / 2; x < img.width; ++x) {
      const auto* p = img.pixel(x, y);
      n += (p[0] == 255 && p[1] == 60) ? 1 : 0;
    }
  return n;
}

TEST(Hud, WarningTurnsTheForceLineRed) {
  Image a, b;
  a.resize(512, 512);
  b.resize(512, 512);
  HudState h;
  h.tip_wall_force_n = 0.2;
  draw_hud(a, h);
  h.tip_wall_force_n = 0.8;  // above the 0.5 N threshold
  draw_hud(b, h);
  EXPECT_EQ(count_red(a, 0, 60), 0);
  EXPECT_GT(count_red(b, 0, 60), 50);
}

TEST(Hud, ARigFaultIsARedLineAboveTheLinkStatus) {
  Image a, b;
  a.resize(512, 512);
  b.resize(512, 512);
  HudState h;
  h.link = LinkStatus::kConnected;
  draw_hud(a, h);
  h.rig_fault = "RIG FAULT ENC ERR";
  draw_hud(b, h);
  // red pixels in the bottom-right block only with the fault line
  EXPECT_EQ(count_red(a, 420, 512), 0);
  EXPECT_GT(count_red(b, 420, 512), 50);
}

}  // namespace
}  // namespace cathlab::render
