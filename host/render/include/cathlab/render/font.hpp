// font — a 5x7 bitmap font (upper-case letters, digits, a little punctuation) for the HUD.
#pragma once

#include <string_view>

#include "cathlab/render/image.hpp"

namespace cathlab::render {

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;
constexpr int kGlyphAdvance = 6;  // one blank column between glyphs

// 7 rows of 5 bits (bit 4 = leftmost column) for a character; lower case maps to upper case,
// unknown characters to a hollow box. Returns false for characters that have no glyph.
bool glyph_rows(char c, unsigned char rows[kGlyphHeight]);

// draws text with its top-left corner at (x, y), each font pixel as a scale x scale block, with
// a one-pixel dark outline so it reads over bright and dark image regions; clipped to the image
void draw_text(Image& img, int x, int y, std::string_view text, Rgba colour, int scale);

// width in pixels of text drawn at scale
inline int text_width(std::string_view text, int scale) {
  return text.empty() ? 0 : static_cast<int>(text.size()) * kGlyphAdvance * scale - scale;
}

}  // namespace cathlab::render
