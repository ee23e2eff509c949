// png — libpng's simplified API does the chunk work; we only check sizes and report errors.
#include "cathlab/render_io/png.hpp"

#include <png.h>

#include <cstring>
#include <stdexcept>

namespace cathlab::render_io {

void write_png(const std::string& path, const render::Image& img) {
  if (img.width <= 0 || img.height <= 0 || img.rgba.size() != static_cast<std::size_t>(img.width) * img.height * 4) {
    throw std::runtime_error("write_png " + path + ": image buffer does not match its size");
  }
  png_image pi;
  std::memset(&pi, 0, sizeof pi);
  pi.version = PNG_IMAGE_VERSION;
  pi.width = static_cast<png_uint_32>(img.width);
  pi.height = static_cast<png_uint_32>(img.height);
  pi.format = PNG_FORMAT_RGBA;
  if (!png_image_write_to_file(&pi, path.c_str(), 0, img.rgba.data(), 0, nullptr)) {
    const std::string msg = pi.message;
    png_image_free(&pi);
    throw std::runtime_error("write_png " + path + ": " + msg);
  }
}

render::Image read_png(const std::string& path) {
  png_image pi;
  std::memset(&pi, 0, sizeof pi);
  pi.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&pi, path.c_str())) {
    throw std::runtime_error("read_png " + path + ": " + pi.message);
  }
  pi.format = PNG_FORMAT_RGBA;
  render::Image img;
  img.resize(static_cast<int>(pi.width), static_cast<int>(pi.height));
  if (!png_image_finish_read(&pi, nullptr, img.rgba.data(), 0, nullptr)) {
    const std::string msg = pi.message;
    png_image_free(&pi);
    throw std::runtime_error("read_png " + path + ": " + msg);
  }
  return img;
}

}  // namespace cathlab::render_io
