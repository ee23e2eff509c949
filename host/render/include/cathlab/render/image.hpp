// image — an 8-bit RGBA picture in memory (what the presenter shows and the PNG writer saves).
#pragma once

#include <cstdint>
#include <vector>

namespace cathlab::render {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // (height x width x 4), row-major, top row first

  void resize(int w, int h) {
    width = w;
    height = h;
    rgba.assign(static_cast<std::size_t>(w) * h * 4, 0);
  }
  std::uint8_t* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  const std::uint8_t* pixel(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
};

}  // namespace cathlab::render
